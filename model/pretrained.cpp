#include "model/pretrained.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "datasets/preprocess.h"
#include "model/weights_io.h"

namespace affctx::train {
namespace {

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? sep : "") + parts[i];
  return out;
}

// The one table from VGG-16's layers to our parameters.
struct Target {
  std::string layer;   // Caffe name
  std::string module;  // ours, without .weight / .bias
  bool required;       // refused when absent or of another shape (the backbone), else reported and kept
};

std::vector<Target> import_table() {
  std::vector<Target> table;
  for (const std::string& conv : vgg16_conv_names()) table.push_back({conv, "backbone." + conv, true});
  table.push_back({"fc6", "detection.fc6", false});
  table.push_back({"fc7", "detection.fc7", false});
  return table;
}

const Variable* find_param(const std::vector<NamedParameter>& params, const std::string& name) {
  for (const auto& [n, v] : params)
    if (n == name) return &v;
  return nullptr;
}

// An affctx weights file (what `affctx weights import --out` writes): our own names, copied by name.
ImportReport import_affctx(const std::filesystem::path& file, const std::vector<NamedParameter>& params) {
  const WeightsFile weights = read_weights(file);
  ImportReport report;
  report.source = file;
  report.format = PretrainedFormat::kAffctx;
  std::set<std::string> taken;
  std::vector<std::string> problems;
  std::vector<std::pair<const Variable*, const Tensor*>> copies;  // only once every check passed
  for (const auto& [name, tensor] : weights.tensors) {
    const Variable* param = find_param(params, name);
    if (!param) {
      report.unused.push_back(name);
      continue;
    }
    if (param->value().shape() != tensor.shape()) {
      problems.push_back(name + " is " + shape_str(param->value().shape()) + " here, " + shape_str(tensor.shape()) +
                         " in the file");
      continue;
    }
    copies.emplace_back(param, &tensor);
    report.filled.emplace_back(name, name);
    taken.insert(name);
  }
  if (!problems.empty())
    throw PretrainedError(file.string() + ": the imported weights do not fit this network (was it imported for "
                          "another config?): " + join(problems, "; "));
  for (const auto& [param, tensor] : copies) copy_into_parameter(*param, *tensor);
  for (const auto& [name, var] : params)
    if (!taken.count(name)) report.kept.emplace_back(name, "not in the file");
  const auto source = weights.attributes.find("imported_from");
  if (source != weights.attributes.end()) report.notes.push_back("imported by affctx weights import from " + source->second);
  return report;
}

}  // namespace

std::array<double, 3> input_means() {
  return {datasets::kDepthMean, datasets::kGreenMean, datasets::kRedMean};
}

std::vector<std::string> ImportReport::filled_names() const {
  std::vector<std::string> out;
  for (const auto& [ours, theirs] : filled) out.push_back(ours);
  return out;
}

std::string ImportReport::summary() const {
  std::ostringstream out;
  out << "imported " << filled.size() << " of " << filled.size() + kept.size() << " parameters from "
      << source.string() << " (" << pretrained_format_name(format) << "); " << kept.size()
      << " kept their initialisation; " << unused.size() << " tensors of the file unused";
  return out.str();
}

std::string ImportReport::text() const {
  std::ostringstream out;
  out << summary() << "\n";
  out << "filled (" << filled.size() << "):\n";
  for (const auto& [ours, theirs] : filled) out << "  " << ours << " <- " << theirs << "\n";
  out << "kept their initialisation (" << kept.size() << "):\n";
  // Group the kept parameters by reason: most are "not in VGG-16" and a list of 50 names says nothing more.
  std::map<std::string, std::vector<std::string>> by_reason;
  std::vector<std::string> order;
  for (const auto& [name, why] : kept) {
    if (!by_reason.count(why)) order.push_back(why);
    by_reason[why].push_back(name);
  }
  for (const std::string& why : order) out << "  " << why << ": " << join(by_reason[why], ", ") << "\n";
  out << "unused tensors of the file (" << unused.size() << "):" << (unused.empty() ? " none" : "") << "\n";
  for (const std::string& name : unused) out << "  " << name << "\n";
  if (!notes.empty()) out << "notes:\n";
  for (const std::string& note : notes) out << "  " << note << "\n";
  return out.str();
}

namespace {

// ImageNet filters respond to the mean-subtracted input in raw 0..255 units: a backbone that first divides by
// input_std would feed them something else.
void check_input_scaling(const std::filesystem::path& file, const AffContextConfig& config) {
  if (config.input_std != 1.0) {
    std::ostringstream v;
    v << config.input_std;
    throw PretrainedError("model.pretrained (" + file.string() + ") with model.input_std: " + v.str() +
                          ": ImageNet VGG-16 weights expect the mean-subtracted input in raw 0..255 units, and the "
                          "backbone would divide it by " + v.str() + " first; set model.input_std: 1 (the "
                          "from-scratch scaling is for He-initialised networks only)");
  }
}

Vgg16File read_vgg16(const std::filesystem::path& file, PretrainedFormat format) {
  Vgg16File vgg;
  switch (format) {
    case PretrainedFormat::kCaffe: vgg = read_caffe_vgg16(file); break;
    case PretrainedFormat::kKeras: vgg = read_keras_vgg16(file); break;
    case PretrainedFormat::kTorchvision: vgg = read_torchvision_vgg16(file, input_means()); break;
    default: break;
  }
  return vgg;
}

// What matching the file's layers to import_table() decided: the copies to make once every check has passed,
// our parameters they fill, the file's tensors they use, and why the import is refused (empty: it is not).
struct LayerMatch {
  std::set<std::string> filled, used;
  std::vector<std::pair<const Variable*, const Tensor*>> copies;
  std::vector<std::string> refusals;
};

// A required layer (the backbone's) that is absent or of another shape refuses the import; an optional one
// (fc6, fc7) is reported in report.kept. What will be filled goes into report.filled.
LayerMatch match_layers(const Vgg16File& vgg, const std::vector<NamedParameter>& params,
                        const AffContextConfig& config, PretrainedFormat format, ImportReport& report) {
  LayerMatch match;
  std::set<std::string>& filled = match.filled;
  std::set<std::string>& used = match.used;
  std::vector<std::pair<const Variable*, const Tensor*>>& copies = match.copies;
  std::vector<std::string>& refusals = match.refusals;
  std::vector<std::string> width_mismatches;  // one message for all of them: they have one cause
  for (const Target& t : import_table()) {
    const auto layer = vgg.layers.find(t.layer);
    const Variable* weight = find_param(params, t.module + ".weight");
    const Variable* bias = find_param(params, t.module + ".bias");
    if (!weight || !bias) throw std::logic_error("import_pretrained: the network has no " + t.module);
    std::string why;
    if (layer == vgg.layers.end()) {
      why = "the file has no " + t.layer;
      if (t.required) {
        refusals.push_back(why + " (is it VGG-16?)");
        continue;
      }
      if (format == PretrainedFormat::kKeras) why += " (a Keras _notop file has no fc1/fc2)";
    } else if (layer->second.weight.shape() != weight->value().shape() ||
               layer->second.bias.shape() != bias->value().shape()) {
      std::ostringstream m;
      m << t.module << ".weight is " << shape_str(weight->value().shape()) << " here, the file's " << t.layer
        << " " << shape_str(layer->second.weight.shape());
      if (t.required) {
        width_mismatches.push_back(m.str());
        continue;
      }
      m << " (model.fc_dim " << config.fc_dim << ", model.roi_size " << config.roi_size
        << "; fc6/fc7 import when fc_dim is 4096 on 512 x 7 x 7 RoI features)";
      why = m.str();
    }
    if (!why.empty()) {
      report.kept.emplace_back(t.module + ".weight", why);
      report.kept.emplace_back(t.module + ".bias", why);
      continue;
    }
    const Vgg16Layer& source = layer->second;
    copies.emplace_back(weight, &source.weight);
    copies.emplace_back(bias, &source.bias);
    report.filled.emplace_back(t.module + ".weight", source.file_names.at(0));
    report.filled.emplace_back(t.module + ".bias", source.file_names.at(1));
    filled.insert(t.module + ".weight");
    filled.insert(t.module + ".bias");
    used.insert(source.file_names.begin(), source.file_names.end());
  }
  if (!width_mismatches.empty()) {
    std::ostringstream m;
    m << width_mismatches.front();
    if (width_mismatches.size() > 1) m << " (and " << width_mismatches.size() - 1 << " more of the 13 convs)";
    m << ": model.backbone_width " << config.backbone_width
      << " changes VGG-16's widths; set model.backbone_width: 1 (ImageNet VGG-16 is width 1)";
    refusals.push_back(m.str());
  }
  return match;
}

// What the report notes about how the imported filters will see this network's input and features.
void add_input_notes(PretrainedFormat format, const AffContextConfig& config, ImportReport& report) {
  if (format == PretrainedFormat::kCaffe || format == PretrainedFormat::kKeras) {
    char note[300];
    std::snprintf(note, sizeof note,
                  "used as stored, like the public code: the file expects B, G, R minus 103.939, 116.779, 123.68; "
                  "our input is depth - %.2f (in blue's slot, channel 0), green - %.2f, red - %.2f",
                  datasets::kDepthMean, datasets::kGreenMean, datasets::kRedMean);
    report.notes.push_back(note);
  }
  if (config.norm != "none")
    report.notes.push_back("model.norm is " + config.norm + ": a normalisation after each imported conv rescales "
                           "what the ImageNet filters respond with (VGG-16 has none)");
  if (config.backbone_pools != 4)
    report.notes.push_back("model.backbone_pools is " + std::to_string(config.backbone_pools) +
                           ": conv" + std::to_string(config.backbone_pools + 1) +
                           "_1 onwards see a finer grid than in ImageNet training (VGG-16 has 4 pools there)");
}

}  // namespace

ImportReport import_pretrained(const std::filesystem::path& file, const AffContextConfig& config,
                               const std::vector<NamedParameter>& params, PretrainedFormat format) {
  check_input_scaling(file, config);
  if (format == PretrainedFormat::kAuto) format = detect_pretrained_format(file);
  if (format == PretrainedFormat::kAffctx) return import_affctx(file, params);
  const Vgg16File vgg = read_vgg16(file, format);

  ImportReport report;
  report.source = file;
  report.format = format;
  report.notes = vgg.notes;
  const LayerMatch match = match_layers(vgg, params, config, format, report);
  if (!match.refusals.empty())
    throw PretrainedError(file.string() + ": cannot import into this network: " + join(match.refusals, "; "));
  for (const auto& [param, value] : match.copies) copy_into_parameter(*param, *value);

  for (const auto& param : params) {
    const std::string& name = param.first;
    if (!match.filled.count(name) && !std::any_of(report.kept.begin(), report.kept.end(),
                                                  [&](const auto& k) { return k.first == name; }))
      report.kept.emplace_back(name, "not part of VGG-16");
  }
  for (const std::string& name : vgg.tensors)
    if (!match.used.count(name)) report.unused.push_back(name);
  add_input_notes(format, config, report);
  return report;
}

}  // namespace affctx::train
