#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace nonobtuse::server {

namespace {

std::string escape(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

std::string labels_text(const Metrics::Labels& labels, const std::string& extra = {}) {
  std::string out;
  for (const auto& [k, v] : labels) out += (out.empty() ? "" : ",") + k + "=\"" + escape(v) + "\"";
  if (!extra.empty()) out += (out.empty() ? "" : ",") + extra;
  return out.empty() ? "" : "{" + out + "}";
}

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

}  // namespace

void Metrics::describe_counter(const std::string& name, const std::string& help) {
  std::lock_guard lock(mutex_);
  Family& f = families_[name];
  f.help = help;
  f.type = "counter";
}

void Metrics::describe_histogram(const std::string& name, const std::string& help,
                                 std::vector<double> bounds) {
  std::lock_guard lock(mutex_);
  Family& f = families_[name];
  f.help = help;
  f.type = "histogram";
  std::sort(bounds.begin(), bounds.end());
  f.bounds = std::move(bounds);
}

void Metrics::gauge(const std::string& name, const std::string& help,
                    std::function<std::vector<std::pair<Labels, double>>()> read) {
  std::lock_guard lock(mutex_);
  Family& f = families_[name];
  f.help = help;
  f.type = "gauge";
  f.read = std::move(read);
}

void Metrics::add(const std::string& name, const Labels& labels, double value) {
  std::lock_guard lock(mutex_);
  Family& f = families_[name];
  if (f.type.empty()) f.type = "counter";
  f.counters[labels] += value;
}

void Metrics::observe(const std::string& name, double value, const Labels& labels) {
  std::lock_guard lock(mutex_);
  Family& f = families_[name];
  Histogram& h = f.histograms[labels];
  if (h.buckets.size() != f.bounds.size()) h.buckets.assign(f.bounds.size(), 0);
  const auto it = std::lower_bound(f.bounds.begin(), f.bounds.end(), value);
  if (it != f.bounds.end()) ++h.buckets[static_cast<size_t>(it - f.bounds.begin())];
  h.sum += value;
  ++h.count;
}

std::string Metrics::render() const {
  // Gauge readers take other locks (queue, store): call them without holding ours.
  std::vector<std::pair<std::string, std::function<std::vector<std::pair<Labels, double>>()>>>
      readers;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [name, f] : families_)
      if (f.read) readers.emplace_back(name, f.read);
  }
  std::map<std::string, std::vector<std::pair<Labels, double>>> gauges;
  for (const auto& [name, read] : readers) gauges[name] = read();

  std::ostringstream out;
  std::lock_guard lock(mutex_);
  for (const auto& [name, f] : families_) {
    out << "# HELP " << name << " " << f.help << "\n# TYPE " << name << " " << f.type << "\n";
    if (f.type == "gauge") {
      for (const auto& [labels, v] : gauges[name])
        out << name << labels_text(labels) << " " << number(v) << "\n";
    } else if (f.type == "histogram") {
      for (const auto& [labels, h] : f.histograms) {
        uint64_t cumulative = 0;
        for (size_t i = 0; i < f.bounds.size(); ++i) {
          cumulative += h.buckets[i];
          out << name << "_bucket" << labels_text(labels, "le=\"" + number(f.bounds[i]) + "\"")
              << " " << cumulative << "\n";
        }
        out << name << "_bucket" << labels_text(labels, "le=\"+Inf\"") << " " << h.count << "\n";
        out << name << "_sum" << labels_text(labels) << " " << number(h.sum) << "\n";
        out << name << "_count" << labels_text(labels) << " " << h.count << "\n";
      }
    } else {
      for (const auto& [labels, v] : f.counters)
        out << name << labels_text(labels) << " " << number(v) << "\n";
    }
  }
  return out.str();
}

std::string LabelBudget::admit(const std::string& value) {
  std::lock_guard lock(mutex_);
  if (admitted_.count(value)) return value;
  if (admitted_.size() >= max_) return kOther;
  admitted_.insert(value);
  return value;
}

}  // namespace nonobtuse::server
