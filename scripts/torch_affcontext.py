#!/usr/bin/python3
"""The AffContext network of layers/affcontext.cpp in PyTorch, built from the same YAML config, for timing.

Usage: scripts/torch_affcontext.py --config configs/affcontext_cpu.yaml [--iterations N] [--warmup W]
                                   [--threads 1,2] [--detection-rois R] [--mask-rois F]
                                   [--infer-proposals P] [--infer-detections D] [--set key=value ...]

Times one training iteration (forward + backward + SGD step) and one inference pass on a synthetic input of the
configured size (the 640x480 UMD frame resized by data.shorter_side / data.max_side), the median of N runs after
W warm-up runs, once per thread count (each in its own process, so peak memory is per run), and prints JSON with
the faster run of each phase, the forward time and FLOPs of each part, and peak RSS.

The same layers (with model.backbone_pools, model.input_std's input scaling and model.norm: group as
nn.GroupNorm with the groups layers/group_norm.cpp picks), channel counts, sizes, RoI counts, RoIAlign
(torchvision.ops.roi_align with the same spatial scale and sampling ratio), region attention, dropout, losses (CE,
smooth-L1, BCE; KL for mask_loss: kl), SGD (momentum, weight decay, the Caffe bias rule and frozen groups of
solver.lr_mult) and gradient clipping as ours.
What differs, on purpose: the anchor, proposal, RoI and mask targets are fixed random targets of the same sizes,
drawn once before timing, and inference runs the detection head on P fixed proposals and the mask branch on D
fixed detections (no proposal decoding, NMS or mask pasting). We time the network, not the target code: compare
with `affctx bench network`'s network_seconds (its time minus its targets part). --detection-rois, --mask-rois,
--infer-proposals and --infer-detections take the counts `affctx bench network` reported, so both sides push
the same number of RoIs through each head.
Run it with /usr/bin/python3 (Debian's python3-torch 1.13 and python3-torchvision 0.14).
"""
import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time

# Idle OpenMP threads spin by default and steal the cores of a shared machine; compare_network_torch.sh sets the
# same policy for affctx. It must be set before torch loads libgomp.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

FRAME_WIDTH, FRAME_HEIGHT = 640, 480  # UMD frames
NUM_AFFORDANCES = 7
MASK_CLASSES = 8


# ---------------------------------------------------------------- config ----
# layers/affcontext_config.h's defaults, for the keys a config leaves out.
MODEL_DEFAULTS = {
    "attention": True, "attribute": True, "mask_loss": "ce", "multi": False, "multi_ranks": 3,
    "attention_alpha": "scalar", "backbone_width": 1.0, "input_std": 1.0, "backbone_pools": 4, "norm": "none",
    "norm_groups": 8, "rpn_channels": 512,
    "anchor_scales": [2, 4, 8, 16, 32], "anchor_ratios": [0.5, 1, 2], "rpn_batch": 256,
    "rpn_fg_fraction": 0.5, "rpn_post_nms_test": 1000, "rois_per_image": 36, "roi_fg_fraction": 0.25,
    "roi_size": 7, "roi_sampling_ratio": 2, "roi_aligned": False, "fc_dim": 4096, "dropout": 0.5,
    "class_specific_bbox": True, "mask_channels": 512, "mask_fine_channels": 512, "deconv1": [8, 4, 1],
    "deconv2": [8, 4, 1], "deconv3": [4, 2, 1], "w_rpn_cls": 1, "w_rpn_bbox": 1, "rpn_sigma": 3, "w_cls": 3,
    "w_bbox": 2, "w_attribute": 1, "w_mask": 3,
}
SOLVER_DEFAULTS = {"lr": 0.001, "momentum": 0.9, "weight_decay": 0.0005, "clip_grad_norm": 0, "bias_lr_mult": 2,
                   "lr_mult": {}}

def deep_merge(base, override):
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def load_yaml(path, seen=()):
    """Reads `path` and its `base:` chain (relative to the including file), the including file overriding."""
    import yaml
    path = os.path.abspath(path)
    if path in seen:
        sys.exit(f"torch_affcontext: base cycle through {path}")
    try:
        with open(path) as f:
            doc = yaml.safe_load(f) or {}
    except OSError as e:
        sys.exit(f"torch_affcontext: cannot read config {path}: {e.strerror}")
    base = doc.pop("base", None)
    if base is None:
        return doc
    return deep_merge(load_yaml(os.path.join(os.path.dirname(path), base), seen + (path,)), doc)


def apply_override(cfg, text):
    """`model.fc_dim=512` -> cfg["model"]["fc_dim"] = 512 (the value read as YAML)."""
    import yaml
    key, sep, value = text.partition("=")
    if not sep:
        sys.exit(f"torch_affcontext: --set expects key=value, got '{text}'")
    node = cfg
    parts = key.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = yaml.safe_load(value)


def input_size(data):
    """Width, height of the network input: layers' datasets::resize_scale and scaled_size on a 640x480 frame."""
    shorter, longer = min(FRAME_WIDTH, FRAME_HEIGHT), max(FRAME_WIDTH, FRAME_HEIGHT)
    scale = data.get("shorter_side", 600) / shorter
    if round(longer * scale) > data.get("max_side", 1000):
        scale = data.get("max_side", 1000) / longer
    return max(1, math.floor(FRAME_WIDTH * scale + 0.5)), max(1, math.floor(FRAME_HEIGHT * scale + 0.5))


def deconv_output(spec, size):
    kernel, stride, pad = spec
    return (size - 1) * stride - 2 * pad + kernel


# ---------------------------------------------------------------- network ----
def build_network(torch, m):
    """The modules of layers/{vgg16,rpn_head,detection_head,mask_branch,region_attention}.cpp, same names."""
    nn = torch.nn
    F = torch.nn.functional

    def he(module):  # He-normal over the fan-in, zero bias (layers/basic_layers.cpp)
        nn.init.normal_(module.weight, 0.0, math.sqrt(2.0 / module.weight[0].numel()))
        nn.init.zeros_(module.bias)
        return module

    def conv(c_in, c_out, k):
        return he(nn.Conv2d(c_in, c_out, k, padding=k // 2))

    def deconv(c_in, c_out, spec):
        kernel, stride, pad = spec
        d = nn.ConvTranspose2d(c_in, c_out, kernel, stride=stride, padding=pad)
        with torch.no_grad():  # Caffe's bilinear filler, each channel upsampling itself (init::bilinear_upsampling)
            f = math.ceil(kernel / 2)
            c = (2 * f - 1 - f % 2) / (2 * f)
            r = torch.arange(kernel, dtype=torch.float32)
            k1 = 1 - (r / f - c).abs()
            d.weight.zero_()
            for i in range(c_in):
                d.weight[i, i % c_out] = k1[:, None] * k1[None, :]
            d.bias.zero_()
        return d

    def group_norm(channels):
        """GroupNorm(norm_groups) as layers/group_norm.cpp: groups cut to the largest divisor of channels; None
        when model.norm is none."""
        if m["norm"] == "none":
            return None
        groups = min(m["norm_groups"], channels)
        while channels % groups:
            groups -= 1
        return nn.GroupNorm(groups, channels, eps=1e-5)

    def conv_norm_relu(conv_module, norm, x):
        x = conv_module(x)
        return F.relu(x if norm is None else norm(x))

    def linear(n_in, n_out, std=0.0):
        lin = nn.Linear(n_in, n_out)
        if std > 0:
            nn.init.normal_(lin.weight, 0.0, std)
            nn.init.zeros_(lin.bias)
            return lin
        return he(lin)

    class Vgg16(nn.Module):
        def __init__(self, width, input_std, pools):
            super().__init__()
            c_in = 3
            self.stages = []
            self.pools = pools
            self.input_scale = 1.0 / input_std
            for s, (base, depth) in enumerate(zip((64, 128, 256, 512, 512), (2, 2, 3, 3, 3))):
                c_out = max(1, math.floor(base * width + 0.5))
                names = []
                for k in range(depth):
                    name = f"conv{s + 1}_{k + 1}"
                    self.add_module(name, conv(c_in, c_out, 3))
                    self.add_module(f"gn{s + 1}_{k + 1}", group_norm(c_out))
                    names.append(name)
                    c_in = c_out
                self.stages.append(names)
            self.out_channels = c_in

        def forward(self, x):  # [1, 3, H, W] -> [1, C, ceil(H/2^pools), ceil(W/2^pools)]
            if self.input_scale != 1.0:  # the input is scaled, not conv1_1's init (layers/vgg16.cpp)
                x = x * self.input_scale
            for s, names in enumerate(self.stages):
                for name in names:
                    x = conv_norm_relu(getattr(self, name), getattr(self, "gn" + name[4:]), x)
                if s < self.pools:
                    x = F.max_pool2d(x, 2, 2, ceil_mode=True)
            return x

    class RpnHead(nn.Module):
        def __init__(self, c_in, channels, anchors):
            super().__init__()
            self.anchors = anchors
            self.conv = conv(c_in, channels, 3)
            self.cls = linear_conv(channels, 2 * anchors, 0.01)
            self.bbox = linear_conv(channels, 4 * anchors, 0.001)

        def forward(self, features):  # -> logits [H*W*A, 2], deltas [H*W*A, 4], position-major, anchor-minor
            h = F.relu(self.conv(features))
            _, _, height, width = features.shape
            logits = self.cls(h).reshape(2 * self.anchors, height, width).permute(1, 2, 0).reshape(-1, 2)
            deltas = self.bbox(h).reshape(4 * self.anchors, height, width).permute(1, 2, 0).reshape(-1, 4)
            return logits, deltas

    def linear_conv(c_in, c_out, std):
        c = nn.Conv2d(c_in, c_out, 1)
        nn.init.normal_(c.weight, 0.0, std)
        nn.init.zeros_(c.bias)
        return c

    class DetectionHead(nn.Module):
        def __init__(self, c_in):
            super().__init__()
            self.dropout = m["dropout"]
            self.fc6 = linear(c_in * m["roi_size"] ** 2, m["fc_dim"])
            self.fc7 = linear(m["fc_dim"], m["fc_dim"])
            self.cls = linear(m["fc_dim"], 2, 0.01)
            self.bbox = linear(m["fc_dim"], 8 if m["class_specific_bbox"] else 4, 0.001)
            self.attribute = linear(m["fc_dim"], NUM_AFFORDANCES, 0.01) if m["attribute"] else None

        def forward(self, rois):  # [R, C, 7, 7] -> objectness [R, 2], deltas [R, 8], attribute [R, 7] or None
            x = rois.reshape(rois.shape[0], -1)
            x = F.dropout(F.relu(self.fc6(x)), self.dropout, self.training)
            x = F.dropout(F.relu(self.fc7(x)), self.dropout, self.training)
            return self.cls(x), self.bbox(x), (self.attribute(x) if self.attribute is not None else None)

    class RegionAttention(nn.Module):
        def __init__(self, channels, alpha_mode):
            super().__init__()
            reduced = max(1, channels // 8)
            self.query = he(nn.Conv2d(channels, reduced, 1))
            self.key = he(nn.Conv2d(channels, reduced, 1))
            self.value = he(nn.Conv2d(channels, channels, 1))
            shape = (1,) if alpha_mode == "scalar" else (1, channels, 1, 1)
            self.alpha = nn.Parameter(torch.full(shape, 0.0 if alpha_mode == "scalar" else 1.0))

        def forward(self, a):  # [R, C, u, v] -> [R, C, u, v]
            r, c, u, v = a.shape
            n = u * v
            q = self.query(a).reshape(r, -1, n)
            k = self.key(a).reshape(r, -1, n)
            val = self.value(a).reshape(r, c, n)
            energy = torch.bmm(q.transpose(1, 2), k)  # [R, n(i), n(j)]
            w = torch.softmax(energy, 1)              # over i
            COUNTER.add(2.0 * r * n * n * q.shape[1] + 2.0 * r * c * n * n)
            return torch.bmm(val, w).reshape(a.shape) * self.alpha + a

    class MaskBranch(nn.Module):
        def __init__(self, c_in):
            super().__init__()
            c, f = m["mask_channels"], m["mask_fine_channels"]
            self.reduce = conv(c_in, c, 1)
            self.conv_a = conv(c, c, 3)
            self.deconv1 = deconv(c, c, m["deconv1"])
            self.conv_b1 = conv(c, c, 3)
            self.conv_b2 = conv(c, c, 3)
            self.attention = RegionAttention(c, m["attention_alpha"]) if m["attention"] else None
            self.deconv2 = deconv(c, f, m["deconv2"])
            self.conv_c1 = conv(f, f, 3)
            self.conv_c2 = conv(f, f, 3)
            self.deconv3 = deconv(f, f, m["deconv3"])
            self.classifier = conv(f, MASK_CLASSES, 1)
            for name, channels in (("reduce", c), ("conv_a", c), ("conv_b1", c), ("conv_b2", c), ("conv_c1", f),
                                   ("conv_c2", f)):
                self.add_module(name + "_gn", group_norm(channels))

        def cnr(self, name, x):
            return conv_norm_relu(getattr(self, name), getattr(self, name + "_gn"), x)

        def forward(self, x):  # [F, C, 7, 7] -> logits [F, 8, M, M]
            x = self.cnr("reduce", x)
            x = self.cnr("conv_a", x)
            x = self.deconv1(x)
            x = self.cnr("conv_b1", x)
            x = self.cnr("conv_b2", x)
            if self.attention is not None:
                x = self.attention(x)
            x = self.deconv2(x)
            x = self.cnr("conv_c1", x)
            x = self.cnr("conv_c2", x)
            return self.classifier(self.deconv3(x))

    class AffContext(nn.Module):
        def __init__(self):
            super().__init__()
            self.backbone = Vgg16(m["backbone_width"], m["input_std"], m["backbone_pools"])
            c = self.backbone.out_channels
            self.rpn = RpnHead(c, m["rpn_channels"], len(m["anchor_scales"]) * len(m["anchor_ratios"]))
            self.detection = DetectionHead(c)
            branches = m["multi_ranks"] if m["multi"] else 1
            self.mask_names = ["mask"] if branches == 1 else [f"mask_rank{r + 1}" for r in range(branches)]
            for name in self.mask_names:
                self.add_module(name, MaskBranch(c))

        def masks(self):
            return [getattr(self, name) for name in self.mask_names]

    return AffContext()


class FlopCounter:
    """2 FLOPs per multiply-add of conv2d, conv_transpose2d, linear and bmm forwards, as autograd/flops.h counts."""

    def __init__(self):
        self.active = False
        self.total = 0.0

    def add(self, flops):
        if self.active:
            self.total += flops

    def attach(self, torch, model):
        nn = torch.nn

        def hook(module, inputs, output):
            x = inputs[0]
            if isinstance(module, nn.Conv2d):
                k = module.weight[0].numel()  # C_in/groups * KH * KW
                self.add(2.0 * output.numel() * k)
            elif isinstance(module, nn.ConvTranspose2d):
                self.add(2.0 * x.numel() * module.weight[0].numel())  # per input pixel: C_out/groups * KH * KW
            elif isinstance(module, nn.Linear):
                self.add(2.0 * x.shape[0] * module.in_features * module.out_features)

        return [mod.register_forward_hook(hook) for mod in model.modules()
                if isinstance(mod, (nn.Conv2d, nn.ConvTranspose2d, nn.Linear))]


COUNTER = FlopCounter()


# ------------------------------------------------------------- the timing ----
def smooth_l1(torch, pred, target, sigma, inside, outside, normalizer):
    """Fast R-CNN smooth-L1 of ops.h: sum(outside * l(inside * (pred - target))) / normalizer."""
    s2 = sigma * sigma
    d = inside * (pred - target)
    ad = d.abs()
    loss = torch.where(ad < 1.0 / s2, 0.5 * s2 * d * d, ad - 0.5 / s2)
    return (outside * loss).sum() / normalizer


def random_boxes(torch, gen, count, width, height, around=None):
    """[count, 5] RoIs (batch index 0, x1, y1, x2, y2) inside the image, or jittered around a box."""
    if around is not None:
        jitter = (torch.rand((count, 4), generator=gen) - 0.5) * 0.2 * torch.tensor(
            [around[2] - around[0], around[3] - around[1]] * 2)
        boxes = torch.tensor(around, dtype=torch.float32)[None, :] + jitter
    else:
        xy = torch.rand((count, 2), generator=gen) * torch.tensor([width * 0.7, height * 0.7])
        wh = (0.1 + 0.3 * torch.rand((count, 2), generator=gen)) * torch.tensor([width, height])
        boxes = torch.cat([xy, xy + wh], 1)
    boxes[:, 0::2] = boxes[:, 0::2].clamp(0, width - 1)
    boxes[:, 1::2] = boxes[:, 1::2].clamp(0, height - 1)
    return torch.cat([torch.zeros((count, 1)), boxes], 1)


def name_rule_matches(pattern, name):
    """model/name_rules.h's rule: a dotted-name prefix whose components may hold * and ?; ** spans components."""
    import fnmatch

    def match(p, n):
        if not p:
            return True
        if p[0] == "**":
            return any(match(p[1:], n[k:]) for k in range(len(n) + 1))
        return bool(n) and fnmatch.fnmatchcase(n[0], p[0]) and match(p[1:], n[1:])
    return match(pattern.split("."), name.split("."))


def name_rule_specificity(pattern):
    parts = [p for p in pattern.split(".") if p != "**"]
    return (len(parts), sum(ch not in "*?" for p in parts for ch in p))


def sgd_groups(model, solver):
    """torch.optim.SGD groups of model/experiment.cpp's parameter_rules: lr_mult by the most specific name rule (0
    freezes), biases at bias_lr_mult times their group's rate without weight decay unless decay_mult says."""
    rules = solver.get("lr_mult", {}) or {}
    decay_rules = solver.get("decay_mult", {}) or {}

    def decide(table, name, fallback):
        best, value = None, fallback
        for pattern, v in table.items():
            if name_rule_matches(pattern, name) and (best is None or name_rule_specificity(pattern) > best):
                best, value = name_rule_specificity(pattern), float(v)
        return value
    groups = {}
    for name, p in model.named_parameters():
        mult = decide(rules, name, 1.0)
        decay = decide(decay_rules, name, 0.0 if name.endswith(".bias") else 1.0)
        if name.endswith(".bias"):
            mult *= float(solver.get("bias_lr_mult", 2))
        if mult == 0:
            p.requires_grad_(False)
            continue
        groups.setdefault((mult, decay), []).append(p)
    lr, wd = float(solver["lr"]), float(solver["weight_decay"])
    return [{"params": ps, "lr": lr * mult, "weight_decay": wd * decay} for (mult, decay), ps in groups.items()]


def run_worker(args, cfg):
    import torch
    import torchvision
    torch.set_num_threads(args.threads)
    roi_align = torchvision.ops.roi_align
    F = torch.nn.functional
    m, solver = cfg["model"], cfg["solver"]
    width, height = input_size(cfg.get("data", {}))
    mask_size = deconv_output(m["deconv3"], deconv_output(m["deconv2"], deconv_output(m["deconv1"], m["roi_size"])))
    torch.manual_seed(cfg.get("seed", 1))
    gen = torch.Generator().manual_seed(7)
    model = build_network(torch, m)
    params = sgd_groups(model, solver)
    sgd = torch.optim.SGD(params, lr=float(solver["lr"]), momentum=float(solver["momentum"]))
    trainable = [p for g in params for p in g["params"]]
    clip = float(solver.get("clip_grad_norm", 0) or 0)
    scale = 1.0 / (1 << m["backbone_pools"])  # AffContextConfig::feat_stride()
    ratio = m["roi_sampling_ratio"]
    aligned = bool(m["roi_aligned"])
    roi = m["roi_size"]

    # The scene of apps/cmd_bench_network.cpp: noise with a brighter object.
    x1, x2, y1, y2 = width // 5, width * 4 // 5 - 1, height // 8, height * 7 // 8 - 1
    image = torch.rand((1, 3, height, width), generator=gen) * 120 - 60
    image[:, :, y1:y2 + 1, x1:x2 + 1] += 80
    gt_box = [float(x1), float(y1), float(x2), float(y2)]

    # ---- fixed random targets of the sizes ours computes ----
    feat_h, feat_w = height, width
    for _ in range(m["backbone_pools"]):
        feat_h, feat_w = (feat_h + 1) // 2, (feat_w + 1) // 2
    num_anchors = feat_h * feat_w * len(m["anchor_scales"]) * len(m["anchor_ratios"])
    labeled = min(num_anchors, m["rpn_batch"])
    order = torch.randperm(num_anchors, generator=gen)
    rpn_labels = torch.full((num_anchors,), -1, dtype=torch.long)
    num_pos = max(1, int(labeled * m["rpn_fg_fraction"]) // 8)
    rpn_labels[order[:labeled]] = 0
    rpn_labels[order[:num_pos]] = 1
    rpn_targets = torch.randn((num_anchors, 4), generator=gen) * 0.1
    rpn_inside = (rpn_labels == 1).float()[:, None].expand(-1, 4).contiguous()
    rpn_outside = (rpn_labels >= 0).float()[:, None].expand(-1, 4).contiguous() / labeled
    num_rois, num_fg = args.detection_rois, args.mask_rois
    rois = torch.cat([random_boxes(torch, gen, num_fg, width, height, gt_box),
                      random_boxes(torch, gen, num_rois - num_fg, width, height)])
    fg_rois = rois[:num_fg].contiguous()
    roi_labels = torch.cat([torch.ones(num_fg, dtype=torch.long), torch.zeros(num_rois - num_fg, dtype=torch.long)])
    box_cols = 8 if m["class_specific_bbox"] else 4
    box_targets = torch.randn((num_rois, box_cols), generator=gen) * 0.1
    box_inside = torch.zeros((num_rois, box_cols))
    box_inside[:num_fg, box_cols - 4:] = 1
    attribute_targets = torch.zeros((num_fg, NUM_AFFORDANCES))
    attribute_targets[:, 0] = attribute_targets[:, 4] = 1
    branches = len(model.mask_names)
    if m["mask_loss"] == "kl":
        mask_targets = [torch.softmax(torch.randn((num_fg, MASK_CLASSES, mask_size, mask_size), generator=gen), 1)
                        for _ in range(branches)]
    else:
        mask_targets = [torch.randint(0, MASK_CLASSES, (num_fg, mask_size, mask_size), generator=gen)
                        for _ in range(branches)]
    proposals = random_boxes(torch, gen, args.infer_proposals, width, height)
    detections = random_boxes(torch, gen, args.infer_detections, width, height, gt_box)

    parts_names = ("backbone", "rpn", "detection", "mask", "targets", "losses")

    def forward_train(parts):
        t = time.perf_counter()

        def mark(name):
            nonlocal t
            now = time.perf_counter()
            parts[name] += now - t
            t = now

        features = model.backbone(image)
        mark("backbone")
        logits, deltas = model.rpn(features)
        mark("rpn")
        terms = [m["w_rpn_cls"] * F.cross_entropy(logits, rpn_labels, ignore_index=-1),
                 m["w_rpn_bbox"] * smooth_l1(torch, deltas, rpn_targets, m["rpn_sigma"], rpn_inside, rpn_outside, 1.0)]
        mark("losses")
        objectness, box_deltas, attribute = model.detection(
            roi_align(features, rois, roi, spatial_scale=scale, sampling_ratio=ratio, aligned=aligned))
        mark("detection")
        terms.append(m["w_cls"] * F.cross_entropy(objectness, roi_labels))
        terms.append(m["w_bbox"] * smooth_l1(torch, box_deltas, box_targets, 1.0, box_inside, box_inside, num_rois))
        if attribute is not None:
            terms.append(m["w_attribute"] * F.binary_cross_entropy_with_logits(attribute[:num_fg], attribute_targets))
        mark("losses")
        mask_features = roi_align(features, fg_rois, roi, spatial_scale=scale, sampling_ratio=ratio, aligned=aligned)
        mask_loss = 0
        for branch, target in zip(model.masks(), mask_targets):
            mask_logits = branch(mask_features)
            mark("mask")
            if m["mask_loss"] == "kl":
                log_p = torch.log_softmax(mask_logits, 1)
                mask_loss = mask_loss + (target * (target.clamp_min(1e-30).log() - log_p)).sum(1).mean()
            else:
                mask_loss = mask_loss + F.cross_entropy(mask_logits, target, ignore_index=-1)
            mark("losses")
        terms.append(m["w_mask"] * mask_loss)
        total = sum(terms)
        mark("losses")
        return total

    def infer(parts):
        with torch.no_grad():
            t = time.perf_counter()

            def mark(name):
                nonlocal t
                now = time.perf_counter()
                parts[name] += now - t
                t = now

            features = model.backbone(image)
            mark("backbone")
            logits, _ = model.rpn(features)
            torch.softmax(logits, 1)
            mark("rpn")
            objectness, _, _ = model.detection(
                roi_align(features, proposals, roi, spatial_scale=scale, sampling_ratio=ratio, aligned=aligned))
            torch.softmax(objectness, 1)
            mark("detection")
            mask_logits = model.masks()[0](
                roi_align(features, detections, roi, spatial_scale=scale, sampling_ratio=ratio, aligned=aligned))
            torch.softmax(mask_logits, 1)
            mark("mask")

    def count_flops(run, *a):
        """FLOPs per part: one untimed pass with the counting hooks on."""
        handles = COUNTER.attach(torch, model)
        flops = {}
        parts = dict.fromkeys(parts_names, 0.0)
        COUNTER.active, COUNTER.total = True, 0.0
        # Attribute each counted FLOP to the part that `mark` closes next.
        last = [0.0]

        class Parts(dict):
            def __setitem__(self, key, value):
                flops[key] = flops.get(key, 0.0) + COUNTER.total - last[0]
                last[0] = COUNTER.total
                super().__setitem__(key, value)

        out = run(Parts(parts), *a)
        COUNTER.active = False
        for h in handles:
            h.remove()
        return {name: flops.get(name, 0.0) for name in parts_names}, out

    def rss():
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024

    def current_rss():
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
        return 0

    setup_rss = current_rss()  # the interpreter, torch, the weights and the targets, before the first run

    def phase(run, step):
        times, cpu, backward, steps, per_part = [], [], [], [], []
        for r in range(args.warmup + args.iterations):
            parts = dict.fromkeys(parts_names, 0.0)
            c0, t0 = time.process_time(), time.perf_counter()
            out = run(parts)
            t1 = time.perf_counter()
            if step:
                out.backward()
                t2 = time.perf_counter()
                if clip > 0:
                    torch.nn.utils.clip_grad_norm_(trainable, clip)
                sgd.step()
                sgd.zero_grad(set_to_none=True)
            t3 = time.perf_counter()
            if step and not math.isfinite(out.item()):
                sys.exit(f"torch_affcontext: the loss is not finite at run {r + 1}")
            if r < args.warmup:
                continue
            times.append(t3 - t0)
            cpu.append(time.process_time() - c0)
            per_part.append(parts)
            if step:
                backward.append(t2 - t1)
                steps.append(t3 - t2)
        return times, cpu, backward, steps, per_part

    def summary(times, cpu, backward, steps, per_part, flops, peak, det_rois, mask_rois, training):
        med = statistics.median(times)
        parts = {name: {"seconds": statistics.median(p[name] for p in per_part), "flops": flops[name]}
                 for name in parts_names}
        out = {"seconds": med, "images_per_second": 1.0 / med, "cpu_seconds": statistics.median(cpu),
               "network_seconds": med - parts["targets"]["seconds"], "forward_flops": sum(flops.values()),
               "peak_rss_bytes": peak, "detection_rois": det_rois, "mask_rois": mask_rois, "parts": parts}
        if training:
            out["backward_seconds"] = statistics.median(backward)
            out["step_seconds"] = statistics.median(steps)
        return out

    # Inference first, as in affctx bench network: the peak after it is the inference peak.
    model.eval()
    infer_flops, _ = count_flops(infer)
    infer_stats = phase(infer, False)
    infer_peak = rss()
    model.train()
    train_flops, loss = count_flops(forward_train)
    loss.backward()  # the counting pass is a warm-up too; drop its gradients
    sgd.zero_grad(set_to_none=True)
    del loss
    train_stats = phase(forward_train, True)
    train_peak = rss()
    return {"threads": args.threads, "input": [width, height], "iterations": args.iterations, "warmup": args.warmup,
            "setup_rss_bytes": setup_rss, "parameters": sum(p.numel() for p in model.parameters()),
            "train": summary(*train_stats, train_flops, train_peak, num_rois, num_fg, True),
            "infer": summary(*infer_stats, infer_flops, infer_peak, args.infer_proposals, args.infer_detections,
                             False),
            "torch": torch.__version__, "torchvision": torchvision.__version__}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", required=True, help="experiment YAML (model, solver and data sizes are used)")
    parser.add_argument("--set", action="append", default=[], help="override a key, e.g. model.fc_dim=512")
    parser.add_argument("--iterations", type=int, default=5, help="timed runs of each phase (median)")
    parser.add_argument("--warmup", type=int, default=1, help="untimed runs of each phase first")
    parser.add_argument("--threads", default="1,2", help="thread counts to try (comma-separated); the faster wins")
    parser.add_argument("--detection-rois", type=int, help="training RoIs of the detection head (default: "
                        "model.rois_per_image)")
    parser.add_argument("--mask-rois", type=int, help="training foreground RoIs of the mask branch (default: "
                        "rois_per_image * roi_fg_fraction)")
    parser.add_argument("--infer-proposals", type=int, help="inference proposals (default: rpn_post_nms_test)")
    parser.add_argument("--infer-detections", type=int, help="inference detections (default: 1)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.iterations < 1 or args.warmup < 0:
        sys.exit("torch_affcontext: --iterations must be >= 1 and --warmup >= 0")

    cfg = load_yaml(args.config)
    for text in args.set:
        apply_override(cfg, text)
    if not isinstance(cfg.get("model", {}), dict) or not isinstance(cfg.get("solver", {}), dict):
        sys.exit(f"torch_affcontext: {args.config}: model: and solver: must be maps")
    cfg["model"] = m = deep_merge(MODEL_DEFAULTS, cfg.get("model", {}))
    cfg["solver"] = deep_merge(SOLVER_DEFAULTS, cfg.get("solver", {}))
    if args.detection_rois is None:
        args.detection_rois = m["rois_per_image"]
    if args.mask_rois is None:
        args.mask_rois = max(1, int(m["rois_per_image"] * m["roi_fg_fraction"]))
    if args.infer_proposals is None:
        args.infer_proposals = m["rpn_post_nms_test"]
    if args.infer_detections is None:
        args.infer_detections = 1
    if not 1 <= args.mask_rois <= args.detection_rois:
        sys.exit("torch_affcontext: need 1 <= --mask-rois <= --detection-rois")

    if args.worker:
        args.threads = int(args.threads)
        print(json.dumps(run_worker(args, cfg)))
        return

    # One process per thread count: torch's thread pool and the peak RSS are per process.
    runs = []
    for threads in [int(t) for t in args.threads.split(",")]:
        cmd = [sys.executable, os.path.abspath(__file__), "--worker", "--config", args.config,
               "--threads", str(threads), "--iterations", str(args.iterations), "--warmup", str(args.warmup),
               "--detection-rois", str(args.detection_rois), "--mask-rois", str(args.mask_rois),
               "--infer-proposals", str(args.infer_proposals), "--infer-detections", str(args.infer_detections)]
        for text in args.set:
            cmd += ["--set", text]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            sys.exit(f"torch_affcontext: the {threads}-thread run failed:\n{proc.stderr}")
        runs.append(json.loads(proc.stdout))
    best = {phase: min(runs, key=lambda r: r[phase]["seconds"]) for phase in ("train", "infer")}
    result = {"config": args.config, "input": runs[0]["input"], "iterations": args.iterations,
              "warmup": args.warmup, "setup_rss_bytes": runs[0]["setup_rss_bytes"], "parameters": runs[0]["parameters"],
              "torch": runs[0]["torch"], "torchvision": runs[0]["torchvision"],
              "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY")}
    for phase in ("train", "infer"):
        result[phase] = dict(best[phase][phase], threads=best[phase]["threads"])
        result[phase]["seconds_by_threads"] = {str(r["threads"]): r[phase]["seconds"] for r in runs}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
