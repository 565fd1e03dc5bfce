// Paths the tests read from: ../shared/meshes beside the repo, tests/tools.
#pragma once

#include <string>

namespace nonobtuse::test {

inline std::string shared_mesh(const std::string& name) {
  return std::string(NONOBTUSE_SHARED_MESHES) + "/" + name;
}

inline const char* kSharedModels[] = {"stanford-bunny", "spot",  "fandisk",
                                      "rocker-arm",     "homer", "cheburashka"};

}  // namespace nonobtuse::test
