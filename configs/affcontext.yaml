# AffContext (paper scale): region attention and the attribute head.
base: base_paper.yaml
model:
  attention: true
  attribute: true
  mask_loss: ce
  multi: false
