# Multi baseline (cpu scale): one mask branch per rank (3).
base: base_cpu.yaml
model:
  attention: false
  attribute: false
  mask_loss: ce
  multi: true
