#include "io/gltf_morph_targets.h"

#include <algorithm>
#include <charconv>

namespace nonobtuse {

namespace {

constexpr std::string_view kPrefix = "morph:";
constexpr uint32_t kFloat = 5126;

}  // namespace

std::string morph_channel_name(size_t target, std::string_view semantic) {
  return std::string(kPrefix) + std::to_string(target) + ":" + std::string(semantic);
}

bool parse_morph_channel(std::string_view name, size_t* target, std::string* semantic) {
  if (!name.starts_with(kPrefix)) return false;
  name.remove_prefix(kPrefix.size());
  const size_t colon = name.find(':');
  if (colon == std::string_view::npos) return false;
  size_t t = 0;
  const auto [end, ec] = std::from_chars(name.data(), name.data() + colon, t);
  if (ec != std::errc() || end != name.data() + colon) return false;
  if (target) *target = t;
  if (semantic) *semantic = std::string(name.substr(colon + 1));
  return true;
}

std::vector<std::vector<EncodedChannel>> encode_morph_targets(const VertexAttributes& attributes) {
  std::vector<std::vector<EncodedChannel>> targets;
  for (const AttributeChannel& c : attributes.channels) {
    size_t t = 0;
    std::string semantic;
    if (!parse_morph_channel(c.name, &t, &semantic) || c.components != 3) continue;
    if (targets.size() <= t) targets.resize(t + 1);
    EncodedChannel e;
    e.name = semantic;
    e.accessor = {{"componentType", kFloat}, {"count", attributes.size()}, {"type", "VEC3"}};
    std::vector<float> xyz(c.values.size());
    std::transform(c.values.begin(), c.values.end(), xyz.begin(),
                   [](double v) { return static_cast<float>(v); });
    e.bytes.assign(reinterpret_cast<const char*>(xyz.data()), xyz.size() * sizeof(float));
    // The validator checks the bounds against the stored floats, so they come from those.
    if (semantic == "POSITION" && !xyz.empty()) {
      float lo[3] = {xyz[0], xyz[1], xyz[2]}, hi[3] = {xyz[0], xyz[1], xyz[2]};
      for (size_t i = 0; i < xyz.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], xyz[i]);
        hi[i % 3] = std::max(hi[i % 3], xyz[i]);
      }
      e.accessor["min"] = {lo[0], lo[1], lo[2]};
      e.accessor["max"] = {hi[0], hi[1], hi[2]};
    }
    targets[t].push_back(std::move(e));
  }
  return targets;
}

}  // namespace nonobtuse
