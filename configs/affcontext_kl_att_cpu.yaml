# AffContext_KL-att (cpu scale): attention, ranked KL mask loss.
base: base_cpu.yaml
model:
  attention: true
  attribute: false
  mask_loss: kl
  multi: false
