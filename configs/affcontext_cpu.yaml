# AffContext (cpu scale): region attention and the attribute head.
base: base_cpu.yaml
model:
  attention: true
  attribute: true
  mask_loss: ce
  multi: false
