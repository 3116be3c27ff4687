# Obj-wise + attention (cpu scale): ablation row 3.
base: base_cpu.yaml
model:
  attention: true
  attribute: false
  mask_loss: ce
  multi: false
