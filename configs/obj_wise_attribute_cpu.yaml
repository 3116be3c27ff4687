# Obj-wise + attribute (cpu scale): ablation row 2.
base: base_cpu.yaml
model:
  attention: false
  attribute: true
  mask_loss: ce
  multi: false
