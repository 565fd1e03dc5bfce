// Open and thin inputs for `bench_remesh --open` (issue 17): the kinds of
// surface a user sends that the shared meshes do not cover, made here so the
// rows are reproducible: sheets with straight borders and corners, a relief,
// a cloth, a bowl and a tube (two boundary loops).
#pragma once

#include <filesystem>
#include <vector>

namespace nonobtuse::bench {

// Writes the inputs as OBJ files into `dir` (created; existing files are
// rewritten, the content is deterministic) and returns their paths.
std::vector<std::filesystem::path> write_open_inputs(const std::filesystem::path& dir);

}  // namespace nonobtuse::bench
