#include "jobs/blob_store.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace nonobtuse::server {

namespace fs = std::filesystem;

DirBlobStore::DirBlobStore(std::string dir, double ttl_s) : dir_(std::move(dir)), ttl_s_(ttl_s) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (!fs::is_directory(dir_)) throw std::runtime_error("blob-dir '" + dir_ + "' is no directory");
}

std::string DirBlobStore::path_of(const std::string& ref) const {
  const std::string name = ref.substr(5);
  // Names are ours (job ids), but a reference read back from Redis is data: no way out of dir_.
  if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos)
    throw std::runtime_error("bad blob reference");
  return dir_ + "/" + name;
}

std::string DirBlobStore::put(const std::string& name, std::string_view bytes, double) {
  const std::string ref = "file:" + name;
  const std::string path = path_of(ref);
  // Written aside and renamed, so a reader on another replica never sees half a file.
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("blob-dir: cannot write " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("blob-dir: cannot rename into " + path);
  }
  return ref;
}

std::optional<std::string> DirBlobStore::get(const std::string& ref) {
  std::ifstream in(path_of(ref), std::ios::binary);
  if (!in) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void DirBlobStore::remove(const std::string& ref) {
  std::error_code ec;
  fs::remove(path_of(ref), ec);
}

void DirBlobStore::sweep() {
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  const auto ttl = std::chrono::duration_cast<fs::file_time_type::duration>(
      std::chrono::duration<double>(ttl_s_));
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    std::error_code e;
    const auto t = entry.last_write_time(e);
    if (!e && now - t > ttl) fs::remove(entry.path(), e);
  }
}

}  // namespace nonobtuse::server
