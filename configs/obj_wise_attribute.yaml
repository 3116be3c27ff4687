# Obj-wise + attribute (paper scale): ablation row 2.
base: base_paper.yaml
model:
  attention: false
  attribute: true
  mask_loss: ce
  multi: false
