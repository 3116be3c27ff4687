# AffContext_KL-att (paper scale): attention, ranked KL mask loss.
base: base_paper.yaml
model:
  attention: true
  attribute: false
  mask_loss: kl
  multi: false
