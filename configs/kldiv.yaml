# KLdiv baseline (paper scale): ranked targets, KL mask loss.
base: base_paper.yaml
model:
  attention: false
  attribute: false
  mask_loss: kl
  multi: false
