# Obj-wise + attention (paper scale): ablation row 3.
base: base_paper.yaml
model:
  attention: true
  attribute: false
  mask_loss: ce
  multi: false
