# KLdiv baseline (cpu scale): ranked targets, KL mask loss.
base: base_cpu.yaml
model:
  attention: false
  attribute: false
  mask_loss: kl
  multi: false
