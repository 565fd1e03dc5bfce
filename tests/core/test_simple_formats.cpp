// Tests over all simple formats (OBJ, OFF, PLY, STL): extreme values through every text and
// exact writer, and bounded garbage / truncation fuzzing of every reader. The per-format tests are
// in test_obj_format.cpp, test_off_format.cpp, test_ply_format.cpp and test_stl_format.cpp.
#include "io/obj_format.h"
#include "io/off_format.h"
#include "io/ply_format.h"
#include "io/stl_format.h"

#include "format_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>

namespace nonobtuse {
namespace {

using namespace test;

TEST(SimpleFormatsRoundTrip, ExtremeValuesSurviveText) {
  TriangleMesh mesh;
  mesh.positions = {{-0.0, std::numeric_limits<double>::denorm_min(), 1e308},
                    {0.1, 1.0 / 3.0, -std::numeric_limits<double>::max()},
                    {std::numeric_limits<double>::min(), 123456789.123456789, -1e-300}};
  mesh.triangles = {{0, 1, 2}, {2, 2, 1}};  // a degenerate face is kept as it is
  for (Reader read : {read_obj, read_off, read_ply}) {
    const std::string bytes = read == read_obj   ? write_obj(mesh)
                              : read == read_off ? write_off(mesh)
                                                 : write_ply(mesh);
    const TriangleMesh back = read(bytes, "x");
    expect_bit_equal(back.positions, mesh.positions);
    EXPECT_EQ(back.triangles, mesh.triangles);
  }
}

// ------------------------------------------------------------------------------------------------
// Garbage and truncation: every reader either returns or throws InputError, on every input.

void read_all(std::string_view bytes) {
  for (Reader read : {read_obj, read_off, read_ply, read_stl}) {
    try {
      read(bytes, "fuzz");
    } catch (const InputError&) {
    }
  }
}

std::vector<std::string> fuzz_seeds() {
  TriangleMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, -1e-3}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  return {
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2//2 3 4\nf -1 -2 -3\n",
      "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n3 0 2 3\n",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
      "float z\nproperty list uchar int n\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n0 0 0 1 5\n1 0 0 0\n0 1 0 2 1 2\n3 0 1 2\n",
      binary_ply(false),
      binary_ply(true),
      write_ply(quad),
      write_stl(quad),
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 "
      "0\nendloop\nendfacet\nendsolid a\n",
  };
}

TEST(SimpleFormatsFuzz, EveryPrefixOfValidFiles) {
  for (const std::string& seed : fuzz_seeds()) {
    for (size_t n = 0; n <= seed.size(); ++n) read_all(std::string_view(seed).substr(0, n));
  }
}

TEST(SimpleFormatsFuzz, RandomMutationsAndGarbage) {
  std::mt19937 rng(20240611);
  const char interesting[] = {'0', '9', '-', ' ', '\n', '/', '.', 'e', '\0', '\xff', '\x7f'};
  for (const std::string& seed : fuzz_seeds()) {
    for (int round = 0; round < 200; ++round) {
      std::string bytes = seed;
      const int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits && !bytes.empty(); ++e) {
        const size_t at = rng() % bytes.size();
        switch (rng() % 4) {
          case 0:
            bytes[at] = static_cast<char>(rng());
            break;
          case 1:
            bytes[at] = interesting[rng() % sizeof interesting];
            break;
          case 2:
            bytes.insert(at, std::string(1 + rng() % 12, '9'));
            break;
          default:
            bytes.erase(at, 1 + rng() % 8);
            break;
        }
      }
      read_all(bytes);
    }
  }
  for (int round = 0; round < 200; ++round) {
    std::string garbage(rng() % 400, '\0');
    for (char& c : garbage) c = static_cast<char>(rng());
    read_all(garbage);
  }
}

}  // namespace
}  // namespace nonobtuse
