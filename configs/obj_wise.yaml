# Obj-wise baseline (paper scale): no attention, no attribute head.
base: base_paper.yaml
model:
  attention: false
  attribute: false
  mask_loss: ce
  multi: false
