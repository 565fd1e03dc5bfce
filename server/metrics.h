// Prometheus metrics in the text exposition format (0.0.4). Counters and
// histograms are updated from any thread; gauges are read at scrape time.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace nonobtuse::server {

class Metrics {
 public:
  using Labels = std::map<std::string, std::string>;

  // Declares a metric so that it is listed (with HELP and TYPE) even before its first sample.
  void describe_counter(const std::string& name, const std::string& help);
  void describe_histogram(const std::string& name, const std::string& help,
                          std::vector<double> bounds);
  // A gauge whose samples are computed when scraped.
  void gauge(const std::string& name, const std::string& help,
             std::function<std::vector<std::pair<Labels, double>>()> read);

  void add(const std::string& name, const Labels& labels = {}, double value = 1);
  void observe(const std::string& name, double value, const Labels& labels = {});

  std::string render() const;

 private:
  struct Histogram {
    std::vector<uint64_t> buckets;  // cumulative counts are formed when rendering
    double sum = 0;
    uint64_t count = 0;
  };
  struct Family {
    std::string help, type;
    std::vector<double> bounds;  // histograms
    std::map<Labels, double> counters;
    std::map<Labels, Histogram> histograms;
    std::function<std::vector<std::pair<Labels, double>>()> read;  // gauges
  };
  mutable std::mutex mutex_;
  std::map<std::string, Family> families_;
};

// Keeps a label's values bounded: the first `max` distinct values keep their
// own series, later ones share kOther, so that a scrape stays small however
// many ids pass through (API keys rotated over months).
class LabelBudget {
 public:
  static constexpr const char* kOther = "_other";
  explicit LabelBudget(size_t max) : max_(max) {}
  // The label value to use for `value`.
  std::string admit(const std::string& value);

 private:
  const size_t max_;
  std::mutex mutex_;
  std::set<std::string> admitted_;
};

}  // namespace nonobtuse::server
