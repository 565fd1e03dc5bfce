// Internal to core/io: a primitive's morph targets carried through a remesh. Their POSITION and
// NORMAL deltas are per-vertex data like any attribute, so they ride in VertexAttributes as
// ordinary channels (interpolated barycentrically, never renormalised: they are offsets, not
// directions) under names no carried glTF attribute can have, and are split back into `targets`
// when the primitive is written.
#pragma once

#include "io/gltf_attributes.h"
#include "mesh/vertex_attributes.h"

#include <string>
#include <string_view>
#include <vector>

namespace nonobtuse {

// The channel of `semantic` ("POSITION" or "NORMAL") of morph target `target`. The name starts
// with none of is_carried_attribute's prefixes, so it never meets a real attribute.
std::string morph_channel_name(size_t target, std::string_view semantic);

// Whether `name` is a morph channel; if so, its target and semantic.
bool parse_morph_channel(std::string_view name, size_t* target, std::string* semantic);

// Per morph target, in target order, its deltas as float32 VEC3 accessors + bytes; POSITION
// deltas with min/max, which glTF requires of a target's POSITION accessor. Empty when
// `attributes` has no morph channel.
std::vector<std::vector<EncodedChannel>> encode_morph_targets(const VertexAttributes& attributes);

}  // namespace nonobtuse
