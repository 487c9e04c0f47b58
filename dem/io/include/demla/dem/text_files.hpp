#pragma once
// Text files and names for every command's files: atomic writes, whole-file reads, and the "did
// you mean" hint of a refused key or option. Numbers as text: demla/text/number.hpp.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace demla::dem {

// Write a text file atomically: <path>.tmp, then rename; the .tmp is removed on failure. Throws
// std::runtime_error naming the file.
void write_text_atomically(const std::filesystem::path& path, std::string_view text);

// An output folder made ready before anything is computed: it exists (or is made) and takes a
// file, and the files a run writes there (`files`, an earlier run's) are removed first, so
// nothing of an earlier run stays beside the new results. Throws std::runtime_error saying what
// failed: "cannot create folder D: ...", "cannot write in folder D", "cannot replace F: ...".
void prepare_output_dir(const std::filesystem::path& dir, std::span<const char* const> files);

// The whole file as bytes; nullopt when it cannot be opened.
std::optional<std::string> read_text_file(const std::filesystem::path& path);

// The names among `candidates` nearest to a mistyped `word`, for a "did you mean" hint: within
// a third of the word's length in edits (at least 2; insertions, deletions, substitutions,
// adjacent swaps), or beginning with the word (3 letters or more), or with the same last
// dotted part ("cliff.tolerance_rel" -> "weathering.tolerance_rel"). The nearest, and those as
// near, in the candidates' order, at most `max`; empty when none is near.
std::vector<std::string> nearest_names(std::string_view word, const std::vector<std::string>& candidates,
                                       std::size_t max = 3);
// "did you mean 'a'?", "did you mean 'a' or 'b'?", "did you mean 'a', 'b' or 'c'?"; each
// name between `open` and `close`; empty for no names.
std::string did_you_mean(const std::vector<std::string>& names, std::string_view open = "'",
                         std::string_view close = "'");

}  // namespace demla::dem
