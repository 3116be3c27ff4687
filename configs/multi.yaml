# Multi baseline (paper scale): one mask branch per rank (3).
base: base_paper.yaml
model:
  attention: false
  attribute: false
  mask_loss: ce
  multi: true
