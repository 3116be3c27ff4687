// affctx weights import --from FILE [--format auto|caffe|keras|torchvision] --config C.yaml --out W.h5 [--set k=v]:
// ImageNet VGG-16 weights (model/pretrained.h) for the network of a config, written as an affctx weights file that
// holds the imported tensors under our names (only those: the rest of the network keeps its initialisation when
// model.pretrained: W.h5 loads it). Prints the import report and writes it beside W.h5 (W.import.txt).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "apps/command.h"
#include "core/atomic_file.h"
#include "layers/affcontext.h"
#include "model/experiment.h"
#include "model/pretrained.h"
#include "model/weights_io.h"

namespace affctx::apps {
namespace {

GroupRegistration weights_group("weights", "Weight files: import ImageNet VGG-16 weights (Caffe, Keras, torchvision)");

struct ImportArgs {
  std::string from, format = "auto", config, out;
  std::vector<std::string> set;
};

Registration import_command("weights import",
                            "ImageNet VGG-16 weights (.caffemodel, Keras .h5, torchvision via "
                            "scripts/convert_torchvision_vgg16.py) -> an affctx weights file for a config",
                            [](CLI::App& sub) {
  auto args = std::make_shared<ImportArgs>();
  sub.add_option("--from", args->from, "the weight file")->required()->check(CLI::ExistingFile);
  sub.add_option("--format", args->format, "auto (default: from the contents), caffe, keras or torchvision")
      ->check(CLI::IsMember({"auto", "caffe", "keras", "torchvision"}));
  sub.add_option("--config,-c", args->config, "the experiment config whose network receives the weights")
      ->required()->check(CLI::ExistingFile);
  sub.add_option("--out,-o", args->out, "the affctx weights file to write (.h5)")->required();
  sub.add_option("--set", args->set, "override a config key (repeatable)");
  sub.callback([args] {
    const train::Experiment ex = train::load_experiment(args->config, args->set);
    // Each step is seconds at VGG-16's size (the network's initialisation, a 528 MB .caffemodel): say which one runs.
    const auto step = [](const std::string& what) { std::cout << "weights import: " << what << std::endl; };
    step("building the network of " + args->config);
    Rng init_rng(ex.seed);
    const AffContext model(ex.model, init_rng);
    const std::vector<NamedParameter> params = model.named_parameters();
    const train::PretrainedFormat format = train::parse_pretrained_format(args->format);
    char size[32];
    std::snprintf(size, sizeof(size), "%.1f MiB",
                  static_cast<double>(std::filesystem::file_size(args->from)) / (1 << 20));
    const train::PretrainedFormat read_as =
        format == train::PretrainedFormat::kAuto ? train::detect_pretrained_format(args->from) : format;
    step("reading " + args->from + " (" + size + ", " + train::pretrained_format_name(read_as) + ")");
    const train::ImportReport report = train::import_pretrained(args->from, ex.model, params, format);
    train::WeightsFile out;
    const std::vector<std::string> filled_names = report.filled_names();
    const std::set<std::string> filled(filled_names.begin(), filled_names.end());
    for (const auto& [name, param] : params)
      if (filled.count(name)) out.tensors.emplace_back(name, param.value());
    out.attributes["imported_from"] = args->from + " (" + train::pretrained_format_name(report.format) + ")";
    out.attributes["import_report"] = report.text();
    out.attributes["config"] = ex.resolved_yaml;
    step("writing " + args->out);
    train::save_weights(args->out, out);
    std::filesystem::path report_path = args->out;
    report_path.replace_extension(".import.txt");
    write_file_atomically(report_path, report.text());
    std::cout << report.text() << "wrote " << args->out << " (" << out.tensors.size() << " tensors) and "
              << report_path.string() << "\n";
  });
});

struct StandinArgs {
  std::string config, out;
  std::vector<std::string> set;
  double input_std = 60;
};

// A stand-in for ImageNet weights where none is at hand (tests, dry runs of a pretrained config on the synthetic
// data): the 13 convs of the config's network at their He initialisation, conv1_1 divided by `input_std` so that
// the raw 0..255 input (model.input_std: 1) gives O(1) activations, as the from-scratch configs' input scaling
// does. It is random, and its attributes say so; its scores say nothing about ImageNet weights.
Registration standin_command("weights standin",
                             "RANDOM stand-in for ImageNet VGG-16 weights (the config's convs, He-initialised), to "
                             "dry-run a pretrained config without the real file",
                             [](CLI::App& sub) {
  auto args = std::make_shared<StandinArgs>();
  sub.add_option("--config,-c", args->config, "the experiment config")->required()->check(CLI::ExistingFile);
  sub.add_option("--out,-o", args->out, "the affctx weights file to write (.h5)")->required();
  sub.add_option("--input-std", args->input_std, "conv1_1 is divided by this (default 60, the input's scale)");
  sub.add_option("--set", args->set, "override a config key (repeatable)");
  sub.callback([args] {
    const train::Experiment ex = train::load_experiment(args->config, args->set);
    std::cout << "weights standin: building the network of " << args->config << std::endl;  // seconds at VGG-16's size
    Rng init_rng(ex.seed + 1000);  // not the training's own initialisation
    const AffContext model(ex.model, init_rng);
    train::WeightsFile out;
    for (const auto& [name, param] : model.named_parameters()) {
      if (name.rfind("backbone.conv", 0) != 0) continue;
      Tensor t = param.value().clone();
      if (name == "backbone.conv1_1.weight")
        for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = static_cast<float>(t.data()[i] / args->input_std);
      out.tensors.emplace_back(name, t);
    }
    out.attributes["imported_from"] = "RANDOM stand-in (affctx weights standin), not ImageNet weights";
    train::save_weights(args->out, out);
    std::cout << "wrote " << args->out << ": " << out.tensors.size()
              << " RANDOM backbone tensors standing in for ImageNet weights\n";
  });
});

}  // namespace
}  // namespace affctx::apps
