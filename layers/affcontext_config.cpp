#include "layers/affcontext_config.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace affctx {

std::string AffContextConfig::variant_name() const {
  if (class_aware()) {
    AffContextConfig objectness = *this;
    objectness.detector = "objectness";
    const std::string name = objectness.variant_name();
    const std::string obj_wise = "Obj-wise";
    return name.compare(0, obj_wise.size(), obj_wise) == 0 ? "AffNet" + name.substr(obj_wise.size())
                                                           : name + "+classes";
  }
  if (multi) return attention || attribute ? "Multi+" + std::string(attention ? "attention" : "attribute") : "Multi";
  if (mask_loss == "kl") {
    if (attention && !attribute) return "AffContext_KL-att";
    if (!attention && !attribute) return "KLdiv";
    return attention ? "AffContext_KL" : "KLdiv+attribute";
  }
  if (attention && attribute) return "AffContext";
  if (attention) return "Obj-wise+attention";
  if (attribute) return "Obj-wise+attribute";
  return "Obj-wise";
}

namespace {

// validate()'s walk over the settings: each one within its range or among its choices.
struct SettingChecker {
  static void fail(const std::string& key, const std::string& why) {
    throw std::invalid_argument("model." + key + ": " + why);
  }
  template <class T>
  void number(const char* key, const T& value, T lo, T hi) {
    if (!(value >= lo && value <= hi)) {
      std::ostringstream s;
      s << "must be in [" << lo << ", " << hi << "], got " << value;
      fail(key, s.str());
    }
  }
  void choice(const char* key, const std::string& value, const std::vector<std::string>& choices) {
    if (std::find(choices.begin(), choices.end(), value) != choices.end()) return;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "'" : ", '") + c + "'";
    fail(key, "expected one of " + list + ", got '" + value + "'");
  }
  void flag(const char*, const bool&) {}
  void list(const char* key, const std::vector<double>& value) {
    if (value.empty()) fail(key, "must not be empty");
  }
  void deconv(const char* key, const DeconvSpec& d) {
    if (d.kernel < 1 || d.stride < 1 || d.pad < 0) fail(key, "expected [kernel, stride, pad] with kernel, stride >= 1");
  }
};

}  // namespace

void AffContextConfig::validate() const {
  SettingChecker checker;
  visit_settings(*this, checker);
  // What must agree across settings.
  if (mask_deconv == "grouped" && mask_fine_channels > 0 && mask_channels % mask_fine_channels != 0)
    SettingChecker::fail("mask_deconv", "grouped needs mask_channels (" + std::to_string(mask_channels) +
                                            ") divisible by mask_fine_channels (" + std::to_string(mask_fine_channels) +
                                            ")");
  if (attention_size() < 1 || mask_size() < 1) SettingChecker::fail("deconv1", "the deconvolutions give an empty mask");
}

}  // namespace affctx
