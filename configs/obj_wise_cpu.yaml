# Obj-wise baseline (cpu scale): no attention, no attribute head.
base: base_cpu.yaml
model:
  attention: false
  attribute: false
  mask_loss: ce
  multi: false
