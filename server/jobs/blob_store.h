// Where a shared job store keeps the bytes of uploads and results: a small
// interface so that Redis, a mounted directory or (later) an object store
// can hold them. A blob is named by the caller and found again by the
// reference put() returns, which says which store holds it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace nonobtuse::server {

class BlobStore {
 public:
  virtual ~BlobStore() = default;
  // Stores `bytes` under `name` for at least `ttl_s` seconds; returns the
  // reference to get() it by. Throws std::runtime_error (or RedisError).
  virtual std::string put(const std::string& name, std::string_view bytes, double ttl_s) = 0;
  // The bytes, or nullopt when they expired or were removed.
  virtual std::optional<std::string> get(const std::string& ref) = 0;
  virtual void remove(const std::string& ref) = 0;
  // Whether `ref` is one of this store's references.
  virtual bool owns(const std::string& ref) const = 0;
  // Drops what outlived its TTL; stores with their own expiry do nothing.
  virtual void sweep() {}
};

// Files in a directory that every replica mounts. References are "file:NAME";
// expiry is by modification time (every replica's sweep removes old files).
class DirBlobStore : public BlobStore {
 public:
  explicit DirBlobStore(std::string dir, double ttl_s);
  std::string put(const std::string& name, std::string_view bytes, double ttl_s) override;
  std::optional<std::string> get(const std::string& ref) override;
  void remove(const std::string& ref) override;
  bool owns(const std::string& ref) const override { return ref.rfind("file:", 0) == 0; }
  void sweep() override;

 private:
  std::string path_of(const std::string& ref) const;
  const std::string dir_;
  const double ttl_s_;
};

}  // namespace nonobtuse::server
