#include "upload.h"

#include "jobs/webhook.h"
#include "mesh/input_error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <functional>

namespace nonobtuse::server {

namespace {

using json = nlohmann::json;

[[noreturn]] void bad_option(const std::string& message) {
  throw ApiError(400, "invalid_options", message);
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return out;
}

// A value as it arrives: text from a query string, or a JSON value.
struct Value {
  const std::string* text = nullptr;
  const json* node = nullptr;
};

double as_number(const std::string& name, const Value& v) {
  if (v.node) {
    if (!v.node->is_number()) bad_option(name + " must be a number");
    const double d = v.node->get<double>();
    if (!std::isfinite(d)) bad_option(name + " must be finite");
    return d;
  }
  double d = 0;
  const std::string& t = *v.text;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), d);
  if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(d))
    bad_option(name + ": '" + t + "' is not a number");
  return d;
}

uint64_t as_count(const std::string& name, const Value& v, uint64_t max) {
  uint64_t n = 0;
  if (v.node) {
    if (!v.node->is_number_integer() ||
        (v.node->is_number_integer() && !v.node->is_number_unsigned() &&
         v.node->get<int64_t>() < 0))
      bad_option(name + " must be a non-negative integer");
    n = v.node->get<uint64_t>();
  } else {
    const std::string& t = *v.text;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), n);
    if (ec != std::errc() || end != t.data() + t.size())
      bad_option(name + ": '" + t + "' is not a non-negative integer");
  }
  if (n > max) bad_option(name + " must be at most " + std::to_string(max));
  return n;
}

bool as_bool(const std::string& name, const Value& v) {
  if (v.node) {
    if (!v.node->is_boolean()) bad_option(name + " must be true or false");
    return v.node->get<bool>();
  }
  const std::string t = lower(*v.text);
  if (t == "true" || t == "1") return true;
  if (t == "false" || t == "0") return false;
  bad_option(name + ": '" + *v.text + "' is not true or false");
}

std::string as_string(const std::string& name, const Value& v) {
  if (v.node) {
    if (!v.node->is_string()) bad_option(name + " must be a string");
    return v.node->get<std::string>();
  }
  return *v.text;
}

MeshFormat as_output_format(const std::string& name, const std::string& s) {
  if (s == "glb") return MeshFormat::kGlb;
  if (s == "gltf") return MeshFormat::kGltf;
  bad_option(name + ": '" + s + "' is not glb or gltf");
}

std::string method_list() {
  std::string out;
  for (const std::string& m : method_names()) out += (out.empty() ? "" : ", ") + m;
  return out;
}

using Setter = std::function<void(JobSpec&, const std::string&, const Value&)>;

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = {
      {"method",
       [](JobSpec& s, const std::string& n, const Value& v) {
         const std::string name = as_string(n, v);
         const auto m = parse_method(name);
         if (!m) bad_option("unknown method '" + name + "' (known: " + method_list() + ")");
         s.options.remesh.method = *m;
       }},
      {"target_faces",
       [](JobSpec& s, const std::string& n, const Value& v) {
         s.options.remesh.target_faces = as_count(n, v, UINT64_MAX);
         if (s.options.remesh.target_faces == 0) bad_option("target_faces must be >= 1");
       }},
      {"target_edge_length",
       [](JobSpec& s, const std::string& n, const Value& v) {
         s.options.remesh.target_edge_length = as_number(n, v);
         if (s.options.remesh.target_edge_length <= 0) bad_option("target_edge_length must be > 0");
       }},
      {"min_angle_deg",
       [](JobSpec& s, const std::string& n, const Value& v) {
         s.options.remesh.angles.min_angle_deg = as_number(n, v);
       }},
      {"max_angle_deg",
       [](JobSpec& s, const std::string& n, const Value& v) {
         s.options.remesh.angles.max_angle_deg = as_number(n, v);
       }},
      {"feature_angle_deg",
       [](JobSpec& s, const std::string& n, const Value& v) {
         s.options.remesh.feature_angle_deg = as_number(n, v);
       }},
      {"keep_size", [](JobSpec& s, const std::string& n,
                       const Value& v) { s.options.remesh.keep_size = as_bool(n, v); }},
      {"time_budget_s", [](JobSpec& s, const std::string& n,
                           const Value& v) { s.options.remesh.time_budget_s = as_number(n, v); }},
      {"format",
       [](JobSpec& s, const std::string& n, const Value& v) {
         s.options.write.format = as_output_format(n, as_string(n, v));
       }},
      {"draco", [](JobSpec& s, const std::string& n,
                   const Value& v) { s.options.write.draco = as_bool(n, v); }},
      {"draco_bits",
       [](JobSpec& s, const std::string& n, const Value& v) {
         const uint64_t bits = as_count(n, v, 30);
         if (bits < 1) bad_option("draco_bits must be in 1..30");
         s.options.write.draco_position_bits = static_cast<int>(bits);
       }},
      {"measure_distance", [](JobSpec& s, const std::string& n,
                              const Value& v) { s.options.measure_distance = as_bool(n, v); }},
      {"repair",
       [](JobSpec& s, const std::string& n, const Value& v) { s.options.repair = as_bool(n, v); }},
      {"callback_url",
       [](JobSpec& s, const std::string& n, const Value& v) {
         s.callback_url = as_string(n, v);
         if (!parse_callback_url(s.callback_url))
           throw ApiError(400, "invalid_callback_url",
                          "callback_url must be an absolute http(s) URL without user info");
       }},
  };
  return table;
}

void apply(JobSpec& spec, const std::string& name, const Value& v) {
  const auto it = setters().find(name);
  if (it == setters().end()) {
    std::string known;
    for (const auto& [k, s] : setters()) known += (known.empty() ? "" : ", ") + k;
    bad_option("unknown option '" + name + "' (known: " + known + ")");
  }
  it->second(spec, name, v);
}

void check(const JobSpec& spec) {
  try {
    validate(spec.options.remesh);
  } catch (const std::invalid_argument& e) {
    bad_option(e.what());
  }
}

}  // namespace

JobSpec parse_job_options(const std::multimap<std::string, std::string>& params) {
  JobSpec spec;
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (params.count(it->first) > 1) bad_option("option '" + it->first + "' is given twice");
    apply(spec, it->first, Value{&it->second, nullptr});
  }
  check(spec);
  return spec;
}

JobSpec parse_job_options_json(std::string_view json_text) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception&) {  // parse_error, and out_of_range for numbers like 1e999
    bad_option("the options part is not valid JSON");
  }
  if (!j.is_object()) bad_option("the options part must be a JSON object");
  JobSpec spec;
  for (const auto& [k, v] : j.items()) apply(spec, k, Value{nullptr, &v});
  check(spec);
  return spec;
}

WriteOptions parse_result_options(const std::multimap<std::string, std::string>& params,
                                  const WriteOptions& stored) {
  JobSpec spec;
  spec.options.write = stored;
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (it->first != "format" && it->first != "draco" && it->first != "draco_bits")
      throw ApiError(400, "bad_request",
                     "unknown parameter '" + it->first + "' (known: format, draco, draco_bits)");
    if (params.count(it->first) > 1)
      throw ApiError(400, "bad_request", "parameter '" + it->first + "' is given twice");
    try {
      apply(spec, it->first, Value{&it->second, nullptr});
    } catch (const ApiError& e) {
      throw ApiError(400, "bad_request", e.what());
    }
  }
  return spec.options.write;
}

MeshFormat upload_format(std::string_view content_type, std::string_view filename,
                         std::string_view bytes) {
  std::string type = lower(content_type.substr(0, content_type.find(';')));
  type.erase(
      std::remove_if(type.begin(), type.end(), [](unsigned char c) { return std::isspace(c); }),
      type.end());
  if (type == "model/gltf-binary") return MeshFormat::kGlb;
  if (type == "model/gltf+json") return MeshFormat::kGltf;
  if (type == "application/x-draco" || type == "application/vnd.google.draco")
    return MeshFormat::kDraco;
  if (!type.empty() && type != "application/octet-stream" && type != "binary/octet-stream") {
    throw ApiError(415, "unsupported_media_type",
                   "Content-Type '" + type +
                       "' is not a mesh (use model/gltf-binary, model/gltf+json, "
                       "application/x-draco, application/octet-stream or multipart/form-data)");
  }
  const std::string name = lower(filename);
  auto ends = [&](std::string_view suffix) {
    return name.size() >= suffix.size() &&
           name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends(".glb")) return MeshFormat::kGlb;
  if (ends(".gltf")) return MeshFormat::kGltf;
  if (ends(".drc")) return MeshFormat::kDraco;
  const MeshFormat sniffed = sniff_format(bytes);
  if (sniffed == MeshFormat::kGlb || sniffed == MeshFormat::kGltf || sniffed == MeshFormat::kDraco)
    return sniffed;
  if (bytes.empty()) throw ApiError(400, "bad_request", "the upload is empty");
  throw ApiError(415, "unknown_format",
                 sniffed == MeshFormat::kUnknown
                     ? "the upload is not a glTF (.glb, .gltf) or Draco (.drc) mesh"
                     : std::string("the upload looks like ") + to_string(sniffed) +
                           "; the service takes glb, gltf and drc");
}

MeshDocument decode_upload(std::string_view bytes, MeshFormat format, const UploadLimits& limits) {
  if (bytes.empty()) throw ApiError(400, "bad_request", "the upload is empty");
  ReadOptions options;
  options.allow_external_files = false;
  options.max_triangles = limits.max_triangles;
  options.max_buffer_bytes = limits.max_buffer_bytes;
  try {
    return read_mesh_bytes(bytes, "upload", format, options);
  } catch (const InputError& e) {
    const std::string code = to_string(e.code());
    const int status = e.code() == InputErrorCode::kTooLarge        ? 413
                       : e.code() == InputErrorCode::kUnknownFormat ? 415
                                                                    : 422;
    throw ApiError(status, code, e.what());
  }
}

}  // namespace nonobtuse::server
