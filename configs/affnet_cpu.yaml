# AffNet baseline (cpu scale): the object-aware AffordanceNet (Do, Nguyen, Reid 2018), the paper's AffNet rows:
# the Obj-wise network (no attention, no attribute head) whose detection branch classifies the 17 UMD categories
# plus background instead of objectness (model.detector: classes). It must have seen every category, so it
# trains and tests on the novel-instance split (category_split.txt), not the paper's novel-category one.
base: obj_wise_cpu.yaml
data:
  split: instance
model:
  detector: classes
