#!/usr/bin/python3
"""Writes a torchvision VGG-16 state dict (.pth) as the HDF5 file `affctx weights import` reads (format torchvision).

    /usr/bin/python3 scripts/convert_torchvision_vgg16.py vgg16-397923af.pth vgg16_torchvision.h5
    build/affctx weights import --from vgg16_torchvision.h5 --config configs/affcontext_umd_cpu.yaml --out W.h5

Needs Debian's python3-torch and python3-h5py (scripts/install_deps.sh --python). Nothing is converted here: each
state-dict entry (features.0.weight ... classifier.6.bias) is written as it is, float32, under its own name, with
the root attribute affctx_source = "torchvision_vgg16". The change of input convention (RGB in [0, 1] with
ImageNet mean/std -> our BGR-order, mean-subtracted 0..255 input with depth in channel 0) is made by affctx itself
(model/vgg16_torchvision.cpp), where it is tested. Accepts a state dict, a dict holding one under "state_dict", or
a pickled torchvision model.
"""
import sys


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        import torch
    except ImportError:
        print("convert_torchvision_vgg16.py: needs torch: apt-get install python3-torch", file=sys.stderr)
        return 1
    try:
        import h5py
    except ImportError:
        print("convert_torchvision_vgg16.py: needs h5py: apt-get install python3-h5py", file=sys.stderr)
        return 1
    source, target = argv[1], argv[2]
    loaded = torch.load(source, map_location="cpu")
    if hasattr(loaded, "state_dict"):
        loaded = loaded.state_dict()
    if isinstance(loaded, dict) and "state_dict" in loaded and isinstance(loaded["state_dict"], dict):
        loaded = loaded["state_dict"]
    if not isinstance(loaded, dict) or "features.0.weight" not in loaded:
        print(f"convert_torchvision_vgg16.py: {source}: no features.0.weight: not a torchvision VGG-16 state dict",
              file=sys.stderr)
        return 1
    with h5py.File(target, "w") as out:
        out.attrs["affctx_source"] = "torchvision_vgg16"
        written = 0
        for name, tensor in loaded.items():
            if not torch.is_tensor(tensor) or not tensor.is_floating_point():
                continue
            out.create_dataset(name, data=tensor.detach().to(torch.float32).numpy())
            written += 1
    print(f"wrote {target} ({written} tensors)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
