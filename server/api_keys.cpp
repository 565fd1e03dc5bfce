#include "api_keys.h"

#include "util.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

namespace nonobtuse::server {

const char* to_string(KeyRole role) {
  switch (role) {
    case KeyRole::kClient:
      return "client";
    case KeyRole::kOperator:
      return "operator";
    case KeyRole::kMetrics:
      return "metrics";
  }
  return "client";
}

namespace {

std::string sha256_hex(std::string_view text) {
  Sha256 d;
  d.update(text);
  return d.hex_digest();
}

// Ids end up in log fields and Prometheus label values: a small alphabet keeps
// both free of escaping, and a leading letter or digit keeps them apart from
// LabelBudget::kOther ("_other").
bool valid_id(std::string_view id) {
  return !id.empty() && id.size() <= 64 && std::isalnum(static_cast<unsigned char>(id[0])) &&
         std::all_of(id.begin(), id.end(), [](unsigned char c) {
           return std::isalnum(c) || c == '.' || c == '_' || c == '-';
         });
}

std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace

std::vector<ApiKey> parse_api_keys(std::string_view text, const std::string& origin) {
  std::vector<ApiKey> keys;
  std::map<std::string, size_t> line_of_digest;
  std::map<std::string, KeyRole> role_of_id;
  size_t number = 0;
  for (size_t pos = 0; pos <= text.size();) {
    const size_t nl = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> f = fields(line);
    if (f.empty() || f[0][0] == '#') continue;
    const std::string where = origin + " line " + std::to_string(number);
    if (keys.size() >= kMaxKeys)
      throw KeyFileError(where + ": more than " + std::to_string(kMaxKeys) + " keys");
    if (f[0].size() > kMaxKeyBytes)
      throw KeyFileError(where + ": a key is longer than " + std::to_string(kMaxKeyBytes) +
                         " bytes");
    ApiKey key;
    key.digest = sha256_hex(f[0]);
    for (size_t i = 1; i < f.size(); ++i) {
      const std::string_view field = f[i];
      if (field.rfind("id=", 0) == 0) {
        key.id = std::string(field.substr(3));
        if (!valid_id(key.id))
          throw KeyFileError(
              where + ": id '" + key.id +
              "' is not 1 to 64 characters of A-Z a-z 0-9 . _ - (the first a letter or digit)");
      } else if (field == "role=client") {
        key.role = KeyRole::kClient;
      } else if (field == "role=operator") {
        key.role = KeyRole::kOperator;
      } else if (field == "role=metrics") {
        key.role = KeyRole::kMetrics;
      } else {
        // Never echo the field: a key pasted with a space in it would land in the log.
        throw KeyFileError(where + ": field " + std::to_string(i + 1) +
                           " is not id=NAME or role=client|operator|metrics (a key cannot "
                           "contain spaces)");
      }
    }
    if (key.id.empty()) key.id = "key-" + key.digest.substr(0, 12);
    if (const auto [it, fresh] = line_of_digest.emplace(key.digest, number); !fresh)
      throw KeyFileError(where + ": repeats the key of line " + std::to_string(it->second));
    if (const auto [it, fresh] = role_of_id.emplace(key.id, key.role);
        !fresh && it->second != key.role) {
      throw KeyFileError(where + ": id '" + key.id + "' has role " + to_string(it->second) +
                         " on an earlier line");
    }
    keys.push_back(std::move(key));
  }
  if (keys.empty()) throw KeyFileError(origin + " holds no key");
  return keys;
}

std::vector<ApiKey> read_api_keys(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw KeyFileError("cannot read '" + path + "'");
  std::string text(kMaxKeyFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw KeyFileError("cannot read '" + path + "'");
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxKeyFileBytes)
    throw KeyFileError("'" + path + "' is larger than " + std::to_string(kMaxKeyFileBytes) +
                       " bytes");
  return parse_api_keys(text, "'" + path + "'");
}

KeyRing::KeyRing(std::string path, std::vector<ApiKey> keys)
    : path_(std::move(path)), set_(make_set(keys)) {
  if (enabled()) last_stamp_ = stamp();
}

std::shared_ptr<const KeyRing::Set> KeyRing::make_set(const std::vector<ApiKey>& keys) {
  auto set = std::make_shared<Set>();
  for (const ApiKey& k : keys) {
    set->by_digest[k.digest] = Requester{k.id, k.role};
    ++set->by_role[k.role];
    set->ids.insert(k.id);
  }
  return set;
}

std::optional<Requester> KeyRing::authenticate(std::string_view authorization) const {
  constexpr std::string_view kPrefix = "Bearer ";
  if (authorization.size() <= kPrefix.size() || authorization.substr(0, kPrefix.size()) != kPrefix)
    return std::nullopt;
  // Looking up the digest of what was presented leaks no more than a digest's
  // prefix through timing, which is no help in finding a key.
  const std::string digest = sha256_hex(authorization.substr(kPrefix.size()));
  std::shared_ptr<const Set> set;
  {
    std::lock_guard lock(mutex_);
    set = set_;
  }
  const auto it = set->by_digest.find(digest);
  if (it == set->by_digest.end()) return std::nullopt;
  return it->second;
}

std::optional<KeyRing::Stamp> KeyRing::stamp() const {
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0) return std::nullopt;
  return Stamp{st.st_dev,          st.st_ino,         st.st_size,        st.st_mtim.tv_sec,
               st.st_mtim.tv_nsec, st.st_ctim.tv_sec, st.st_ctim.tv_nsec};
}

std::optional<KeyRing::Reload> KeyRing::reload(bool force) {
  if (!enabled()) return std::nullopt;
  std::lock_guard reload_lock(reload_mutex_);
  std::optional<Stamp> before = stamp();
  if (!force && before == last_stamp_) return std::nullopt;
  Reload r;
  std::vector<ApiKey> keys;
  // A file that changes while it is read (an editor saving in place) is read
  // again rather than acted on by halves.
  bool settled = false;
  for (int attempt = 0; attempt < 3 && !settled; ++attempt) {
    if (attempt > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      before = stamp();
    }
    r = Reload{};
    try {
      keys = read_api_keys(path_);
    } catch (const KeyFileError& e) {
      r.ok = false;
      r.error = e.what();
    }
    settled = stamp() == before;
  }
  std::lock_guard lock(mutex_);
  if (!settled) {
    r.ok = false;
    r.error = "'" + path_ + "' kept changing while it was read";
  } else {
    last_stamp_ = before;
  }
  if (!r.ok) {
    for (const auto& [role, n] : set_->by_role) r.keys += n;
    return r;
  }
  auto next = make_set(keys);
  const std::set<std::string>& old_ids = set_->ids;
  const std::set<std::string>& new_ids = next->ids;
  std::set_difference(new_ids.begin(), new_ids.end(), old_ids.begin(), old_ids.end(),
                      std::back_inserter(r.added_ids));
  std::set_difference(old_ids.begin(), old_ids.end(), new_ids.begin(), new_ids.end(),
                      std::back_inserter(r.removed_ids));
  r.keys = keys.size();
  set_ = std::move(next);
  return r;
}

std::map<KeyRole, size_t> KeyRing::count_by_role() const {
  std::lock_guard lock(mutex_);
  return set_->by_role;
}

bool KeyRing::has_id(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return set_->ids.count(id) > 0;
}

}  // namespace nonobtuse::server
