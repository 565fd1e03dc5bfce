#include "io/draco_codec.h"

#include "mesh/input_error.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <cmath>

namespace nonobtuse {

namespace {

Vec3 read_vec3(const draco::PointAttribute& attribute, draco::PointIndex point) {
  float value[3] = {0, 0, 0};
  attribute.ConvertValue<float, 3>(attribute.mapped_index(point), value);
  return Vec3(value[0], value[1], value[2]);
}

}  // namespace

DracoDecoded decode_draco(std::string_view bytes, const std::string& where, int position_id) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) {
    throw InputError(InputErrorCode::kDracoDecodeFailed,
                     where + ": not a Draco bitstream (" + type.status().error_msg_string() + ")");
  }
  if (type.value() != draco::TRIANGULAR_MESH) {
    throw InputError(InputErrorCode::kEmpty,
                     where + ": the Draco data is a point cloud, not a triangle mesh");
  }
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    throw InputError(InputErrorCode::kDracoDecodeFailed,
                     where + ": corrupt Draco data (" + decoded.status().error_msg_string() + ")");
  }
  const draco::Mesh& mesh = *decoded.value();
  const draco::PointAttribute* positions =
      position_id >= 0 ? mesh.GetAttributeByUniqueId(static_cast<uint32_t>(position_id))
                       : mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (positions == nullptr) {
    throw InputError(InputErrorCode::kMalformed,
                     where + ": the Draco data has no position attribute" +
                         (position_id >= 0 ? " with id " + std::to_string(position_id) : ""));
  }
  if (positions->num_components() != 3) {
    throw InputError(InputErrorCode::kMalformed, where + ": Draco positions have " +
                                                     std::to_string(positions->num_components()) +
                                                     " components, not 3");
  }

  DracoDecoded out;
  const uint32_t num_points = mesh.num_points();
  out.mesh.positions.resize(num_points);
  for (uint32_t i = 0; i < num_points; ++i) {
    const Vec3 p = read_vec3(*positions, draco::PointIndex(i));
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      throw InputError(InputErrorCode::kNonFinite,
                       where + ": Draco position " + std::to_string(i) + " is not finite");
    }
    out.mesh.positions[i] = p;
  }
  out.mesh.triangles.resize(mesh.num_faces());
  for (uint32_t f = 0; f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = face[k].value();
      if (v >= num_points) {
        throw InputError(InputErrorCode::kOutOfRange, where + ": Draco face " + std::to_string(f) +
                                                          " uses point " + std::to_string(v) +
                                                          " of " + std::to_string(num_points));
      }
      out.mesh.triangles[f][k] = v;
    }
  }
  for (int a = 0; a < mesh.num_attributes(); ++a) {
    const draco::PointAttribute* attribute = mesh.attribute(a);
    if (attribute == positions) continue;
    if (attribute->attribute_type() == draco::GeometryAttribute::NORMAL &&
        attribute->num_components() == 3 && out.normals.empty()) {
      out.normals.resize(num_points);
      for (uint32_t i = 0; i < num_points; ++i) {
        out.normals[i] = read_vec3(*attribute, draco::PointIndex(i));
      }
      continue;
    }
    out.other.push_back(draco::GeometryAttribute::TypeToString(attribute->attribute_type()));
  }
  return out;
}

namespace {

draco::DataType draco_type(uint32_t component_type) {
  switch (component_type) {
    case 5120:
      return draco::DT_INT8;
    case 5121:
      return draco::DT_UINT8;
    case 5122:
      return draco::DT_INT16;
    case 5123:
      return draco::DT_UINT16;
    default:
      return draco::DT_FLOAT32;
  }
}

int add_extra_attribute(draco::Mesh& mesh, const DracoExtraAttribute& extra, uint32_t num_points) {
  using Type = draco::GeometryAttribute::Type;
  const Type type = extra.kind == DracoExtraAttribute::Kind::kTexcoord ? Type::TEX_COORD
                    : extra.kind == DracoExtraAttribute::Kind::kColor  ? Type::COLOR
                                                                       : Type::GENERIC;
  const draco::DataType data_type = draco_type(extra.component_type);
  const int64_t element = draco::DataTypeLength(data_type) * extra.components;
  draco::GeometryAttribute layout;
  layout.Init(type, nullptr, static_cast<uint8_t>(extra.components), data_type, false, element, 0);
  const int id = mesh.AddAttribute(layout, true, num_points);
  draco::PointAttribute* attribute = mesh.attribute(id);
  for (uint32_t i = 0; i < num_points; ++i) {
    attribute->SetAttributeValue(draco::AttributeValueIndex(i), extra.bytes.data() + i * element);
  }
  return id;
}

}  // namespace

DracoEncoded encode_draco(const TriangleMesh& input, const std::vector<Vec3>& normals,
                          int position_bits, const std::vector<DracoExtraAttribute>& extra) {
  draco::Mesh mesh;
  const uint32_t num_points = static_cast<uint32_t>(input.positions.size());
  mesh.set_num_points(num_points);

  auto add_vec3_attribute = [&](draco::GeometryAttribute::Type type, const std::vector<Vec3>& v) {
    draco::GeometryAttribute layout;
    layout.Init(type, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
    const int id = mesh.AddAttribute(layout, true, num_points);
    draco::PointAttribute* attribute = mesh.attribute(id);
    for (uint32_t i = 0; i < num_points; ++i) {
      const float value[3] = {static_cast<float>(v[i][0]), static_cast<float>(v[i][1]),
                              static_cast<float>(v[i][2])};
      attribute->SetAttributeValue(draco::AttributeValueIndex(i), value);
    }
    return id;
  };
  const int position_att = add_vec3_attribute(draco::GeometryAttribute::POSITION, input.positions);
  int normal_att = -1;
  if (!normals.empty()) {
    normal_att = add_vec3_attribute(draco::GeometryAttribute::NORMAL, normals);
  }
  std::vector<int> extra_atts;
  for (const DracoExtraAttribute& e : extra) {
    extra_atts.push_back(add_extra_attribute(mesh, e, num_points));
  }
  mesh.SetNumFaces(input.triangles.size());
  for (size_t f = 0; f < input.triangles.size(); ++f) {
    const Triangle& t = input.triangles[f];
    mesh.SetFace(draco::FaceIndex(static_cast<uint32_t>(f)),
                 {draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])});
  }

  draco::Encoder encoder;
  if (position_bits > 0) {
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, position_bits);
  }
  encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok()) {
    throw std::runtime_error("Draco encoding failed: " + status.error_msg_string());
  }
  DracoEncoded out;
  out.bytes.assign(buffer.data(), buffer.size());
  out.position_id = static_cast<int>(mesh.attribute(position_att)->unique_id());
  if (normal_att >= 0) out.normal_id = static_cast<int>(mesh.attribute(normal_att)->unique_id());
  for (int att : extra_atts)
    out.extra_ids.push_back(static_cast<int>(mesh.attribute(att)->unique_id()));
  return out;
}

}  // namespace nonobtuse
