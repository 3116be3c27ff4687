#include "train/weight_average.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>

namespace affctx::train {

WeightAverage::WeightAverage(const std::vector<NamedParameter>& params, double decay)
    : params_(params), decay_(decay) {
  if (!(decay > 0.0 && decay < 1.0)) throw std::invalid_argument("WeightAverage: decay must be in (0, 1)");
  for (const auto& [name, param] : params_) average_.emplace_back(name, param.value().clone());
}

double WeightAverage::decay_at(int64_t step) const {
  return std::min(decay_, (1.0 + static_cast<double>(step)) / (10.0 + static_cast<double>(step)));
}

void WeightAverage::update(int64_t step) {
  const float d = static_cast<float>(decay_at(step));
  for (size_t i = 0; i < params_.size(); ++i) {
    const Tensor& w = params_[i].second.value();
    Tensor& a = average_[i].second;
    const float* src = w.data();
    float* dst = a.data();
    const int64_t n = a.numel();
    for (int64_t k = 0; k < n; ++k) dst[k] = d * dst[k] + (1.f - d) * src[k];
  }
}

void WeightAverage::load(const NamedTensors& saved, const std::string& source) {
  std::map<std::string, const Tensor*> by_name;
  for (const auto& [name, tensor] : saved) by_name[name] = &tensor;
  std::ostringstream problems;
  int count = 0;
  for (auto& [name, tensor] : average_) {
    const auto it = by_name.find(name);
    if (it == by_name.end()) {
      problems << "\n  " << name << ": missing";
      ++count;
    } else if (it->second->shape() != tensor.shape()) {
      problems << "\n  " << name << ": wrong shape";
      ++count;
    }
  }
  if (count > 0)
    throw std::runtime_error(source + ": the weight average does not match the network (" + std::to_string(count) +
                             " problem(s)):" + problems.str());
  for (auto& [name, tensor] : average_) tensor = by_name.at(name)->clone();
}

void WeightAverage::append_to(NamedTensors* optimizer_state) const {
  for (const auto& [name, tensor] : average_) optimizer_state->emplace_back(kAveragePrefix + name, tensor);
}

NamedTensors WeightAverage::take_from(NamedTensors* optimizer_state) {
  const std::string prefix = kAveragePrefix;
  NamedTensors rest, averaged;
  for (auto& [name, tensor] : *optimizer_state) {
    if (name.rfind(prefix, 0) == 0) averaged.emplace_back(name.substr(prefix.size()), std::move(tensor));
    else rest.emplace_back(std::move(name), std::move(tensor));
  }
  *optimizer_state = std::move(rest);
  return averaged;
}

}  // namespace affctx::train
