// Text files and names (text_files.hpp).
#include "demla/dem/text_files.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace demla::dem {

namespace fs = std::filesystem;

namespace {

// Edit distance (insertions, deletions, substitutions, adjacent swaps).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string_view last_part(std::string_view s) {
  const auto dot = s.find_last_of('.');
  return dot == std::string_view::npos ? s : s.substr(dot + 1);
}

}  // namespace

void prepare_output_dir(const fs::path& dir, std::span<const char* const> files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("cannot create folder " + dir.string() + ": " + (ec ? ec.message() : std::string("not a folder")));
  const fs::path probe = dir / ".demla_write_probe";
  {
    std::ofstream p(probe);
    if (!(p << "probe\n")) throw std::runtime_error("cannot write in folder " + dir.string());
  }
  fs::remove(probe, ec);
  for (const char* name : files) {
    fs::remove(dir / name, ec);
    if (ec) throw std::runtime_error("cannot replace " + (dir / name).string() + ": " + ec.message());
  }
}

std::vector<std::string> nearest_names(std::string_view word, const std::vector<std::string>& candidates,
                                       std::size_t max) {
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);  // farthest edit count accepted
  std::vector<std::pair<std::size_t, std::string>> near;  // (distance, name), candidates' order
  for (const std::string& c : candidates) {
    if (c == word || std::any_of(near.begin(), near.end(), [&](const auto& p) { return p.second == c; })) continue;
    std::size_t dist = edit_distance(word, c);
    if (word.size() >= 3 && std::string_view(c).substr(0, word.size()) == word) dist = std::min<std::size_t>(dist, 1);
    if (word.find('.') != std::string_view::npos && last_part(c) == last_part(word)) dist = std::min<std::size_t>(dist, 1);
    if (dist <= limit) near.emplace_back(dist, c);
  }
  std::stable_sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (const auto& [dist, name] : near) {
    if (out.size() == max || dist > near.front().first) break;
    out.push_back(name);
  }
  return out;
}

std::string did_you_mean(const std::vector<std::string>& names, std::string_view open, std::string_view close) {
  if (names.empty()) return {};
  std::string s = "did you mean ";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += i + 1 == names.size() ? " or " : ", ";
    s += std::string(open) + names[i] + std::string(close);
  }
  return s + "?";
}

void write_text_atomically(const fs::path& path, std::string_view text) {
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write '" + tmp.string() + "' (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
  }
}

std::optional<std::string> read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream buf;
  buf << in.rdbuf();
  return std::move(buf).str();
}

}  // namespace demla::dem
