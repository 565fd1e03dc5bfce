#include "io/mesh_document.h"

#include "io/corner_attributes.h"
#include "io/draco_codec.h"
#include "io/gltf_read.h"
#include "io/obj_format.h"
#include "io/off_format.h"
#include "io/ply_format.h"
#include "io/stl_format.h"
#include "mesh/input_error.h"
#include "mesh/weld.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace nonobtuse {

const char* to_string(MeshFormat format) {
  switch (format) {
    case MeshFormat::kGlb:
      return "glb";
    case MeshFormat::kGltf:
      return "gltf";
    case MeshFormat::kDraco:
      return "drc";
    case MeshFormat::kObj:
      return "obj";
    case MeshFormat::kPly:
      return "ply";
    case MeshFormat::kOff:
      return "off";
    case MeshFormat::kStl:
      return "stl";
    case MeshFormat::kUnknown:
      break;
  }
  return "unknown";
}

MeshFormat format_from_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".glb") return MeshFormat::kGlb;
  if (ext == ".gltf") return MeshFormat::kGltf;
  if (ext == ".drc") return MeshFormat::kDraco;
  if (ext == ".obj") return MeshFormat::kObj;
  if (ext == ".ply") return MeshFormat::kPly;
  if (ext == ".off") return MeshFormat::kOff;
  if (ext == ".stl") return MeshFormat::kStl;
  return MeshFormat::kUnknown;
}

MeshFormat sniff_format(std::string_view bytes) {
  auto starts = [&](std::string_view magic) { return bytes.substr(0, magic.size()) == magic; };
  if (starts("glTF")) return MeshFormat::kGlb;
  if (starts("DRACO")) return MeshFormat::kDraco;
  if (starts("ply")) return MeshFormat::kPly;
  if (starts("OFF") || starts("COFF") || starts("NOFF")) return MeshFormat::kOff;
  size_t i = 0;
  if (starts("\xEF\xBB\xBF")) i = 3;  // UTF-8 byte order mark
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  if (i < bytes.size() && bytes[i] == '{') return MeshFormat::kGltf;
  if (starts("solid")) return MeshFormat::kStl;
  if (bytes.size() >= 84) {  // binary STL: 80-byte header, count, 50 bytes per triangle
    uint32_t n;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50ull * n) return MeshFormat::kStl;
  }
  if (i < bytes.size() && (bytes.substr(i, 2) == "v " || bytes[i] == '#' ||
                           bytes.substr(i, 2) == "o " || bytes.substr(i, 7) == "mtllib ")) {
    return MeshFormat::kObj;
  }
  return MeshFormat::kUnknown;
}

TriangleMesh MeshDocument::combined() const {
  TriangleMesh all;
  for (const MeshUnit& unit : units) append(all, unit.mesh);
  return all;
}

size_t MeshDocument::triangle_count() const {
  size_t n = 0;
  for (const MeshUnit& unit : units) n += unit.mesh.triangles.size();
  return n;
}

namespace {

MeshDocument single_unit(TriangleMesh mesh, MeshFormat format, const std::string& name,
                         const ReadOptions& options, bool weld) {
  if (mesh.triangles.size() > options.max_triangles) {
    throw InputError(InputErrorCode::kTooLarge,
                     name + ": " + std::to_string(mesh.triangles.size()) +
                         " triangles exceed the limit of " + std::to_string(options.max_triangles));
  }
  if (mesh.triangles.empty()) {
    throw InputError(InputErrorCode::kEmpty, name + ": the file holds no triangles (" +
                                                 std::to_string(mesh.positions.size()) +
                                                 " vertices, 0 faces)");
  }
  MeshDocument doc;
  doc.format = format;
  MeshUnit unit;
  unit.name = std::filesystem::path(name).filename().string();
  unit.input_vertices = mesh.positions.size();
  unit.mesh = weld ? weld_by_position(mesh) : std::move(mesh);
  doc.units.push_back(std::move(unit));
  return doc;
}

// A PLY's per-vertex data as the attributes of `mesh` (the file's vertices and triangles):
// per-vertex values are per-corner values that every corner of a vertex shares, which OBJ's path
// (to_vertex_attributes) turns into attribute vertices. Kinds the file has in part, and
// texture coordinates that are not finite, are dropped with a warning.
VertexAttributes ply_vertex_attributes(const TriangleMesh& mesh, PlyVertexData&& data,
                                       const std::string& name,
                                       std::vector<std::string>& warnings) {
  for (const std::string& kind : data.unread) {
    warnings.push_back(name + ": the vertex " + kind +
                       " lack a component (e.g. red without blue): not carried over");
  }
  const auto finite = [](const std::array<double, 3>& t) {
    return std::all_of(t.begin(), t.end(), [](double x) { return std::isfinite(x); });
  };
  if (!std::all_of(data.texcoords.begin(), data.texcoords.end(), finite)) {
    warnings.push_back(name +
                       ": a texture coordinate is not a finite number: none are carried over");
    data.texcoords.clear();
  }
  CornerAttributes corners;
  auto refs = [&](std::vector<uint32_t>& out) {
    out.reserve(3 * mesh.triangles.size());
    for (const Triangle& t : mesh.triangles) out.insert(out.end(), t.begin(), t.end());
  };
  const size_t n = mesh.positions.size();
  if (!data.texcoords.empty() && data.texcoords.size() == n) {
    corners.texcoords = std::move(data.texcoords);
    refs(corners.corner_texcoords);
  }
  if (!data.normals.empty() && data.normals.size() == n) {
    corners.normals = std::move(data.normals);
    refs(corners.corner_normals);
  }
  if (!data.colours.empty() && data.colours.size() == n) {
    corners.colours = std::move(data.colours);
    corners.colour_components = data.colour_components;
    refs(corners.corner_colours);
  }
  if (corners.empty()) return {};
  return to_vertex_attributes(mesh, corners, name, warnings);
}

MeshDocument read_any(std::string_view bytes, const std::string& name, MeshFormat format,
                      const ReadOptions& options, const std::filesystem::path& dir) {
  if (bytes.empty()) throw InputError(InputErrorCode::kEmpty, name + ": the file is empty");
  if (format == MeshFormat::kUnknown) format = sniff_format(bytes);
  switch (format) {
    case MeshFormat::kGlb:
      return read_glb(bytes, name, options, dir);
    case MeshFormat::kGltf:
      return read_gltf_json(bytes, name, options, dir);
    case MeshFormat::kDraco: {
      DracoDecoded decoded = decode_draco(bytes, name);
      MeshDocument doc = single_unit(std::move(decoded.mesh), format, name, options, true);
      for (const std::string& a : decoded.other) {
        doc.warnings.push_back(name + ": Draco attribute " + a +
                               " is dropped (not carried over yet)");
      }
      return doc;
    }
    // Text and simple binary formats keep the file's vertices as they are: they
    // already share vertices, and a report must describe the file as written.
    case MeshFormat::kObj: {
      CornerAttributes attributes;
      std::vector<std::string> warnings;
      TriangleMesh mesh = read_obj_with_attributes(bytes, name, attributes, warnings);
      MeshDocument doc = single_unit(std::move(mesh), format, name, options, false);
      MeshUnit& unit = doc.units[0];
      if (!attributes.empty())
        unit.vertex_attributes = to_vertex_attributes(unit.mesh, attributes, name, warnings);
      doc.warnings.insert(doc.warnings.end(), warnings.begin(), warnings.end());
      return doc;
    }
    case MeshFormat::kPly: {
      PlyVertexData data;
      MeshDocument doc = single_unit(read_ply(bytes, name, data), format, name, options, false);
      MeshUnit& unit = doc.units[0];
      unit.vertex_attributes =
          ply_vertex_attributes(unit.mesh, std::move(data), name, doc.warnings);
      return doc;
    }
    case MeshFormat::kOff:
      return single_unit(read_off(bytes, name), format, name, options, false);
    case MeshFormat::kStl:
      return single_unit(read_stl(bytes, name), format, name, options, false);
    case MeshFormat::kUnknown:
      break;
  }
  throw InputError(
      InputErrorCode::kUnknownFormat,
      name + ": unrecognised mesh format (expected glb, gltf, drc, obj, ply, off or stl)");
}

}  // namespace

MeshDocument read_mesh_file(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(InputErrorCode::kUnreadable, path + ": is a directory, not a mesh file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(InputErrorCode::kUnreadable, path + ": cannot open the file");
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(InputErrorCode::kUnreadable, path + ": cannot read the file size");
  if (size > options.max_buffer_bytes) {
    throw InputError(InputErrorCode::kTooLarge, path + ": " + std::to_string(size) +
                                                    " bytes exceed the limit of " +
                                                    std::to_string(options.max_buffer_bytes));
  }
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<uintmax_t>(in.gcount()) != size) {
    throw InputError(InputErrorCode::kUnreadable, path + ": read failed");
  }
  const std::filesystem::path dir = options.allow_external_files
                                        ? std::filesystem::path(path).parent_path()
                                        : std::filesystem::path();
  return read_any(bytes, path, format_from_path(path), options, dir.empty() ? "." : dir);
}

MeshDocument read_mesh_bytes(std::string_view bytes, const std::string& name, MeshFormat format,
                             const ReadOptions& options) {
  ReadOptions no_files = options;
  no_files.allow_external_files = false;  // bytes from elsewhere never read local files
  return read_any(bytes, name, format, no_files, {});
}

}  // namespace nonobtuse
