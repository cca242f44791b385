#include "io/batch_list.h"

#include <fstream>
#include <sstream>
#include <string_view>

#include "core/error.h"
#include "io/lines.h"

namespace anisofit {

std::vector<std::filesystem::path> read_batch_list(const std::string& list_path) {
  constexpr std::size_t kMaxPathBytes = 4096;  // PATH_MAX
  std::ifstream in(list_path, std::ios::binary);
  if (!in) throw Error("cannot read the list '" + list_path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error("cannot read the list '" + list_path + "'");
  const std::string all = text.str();
  const std::filesystem::path folder = std::filesystem::path(list_path).parent_path();
  std::vector<std::filesystem::path> out;
  std::size_t number = 0;
  for_each_line(all, [&](std::string_view line, bool) {
    ++number;
    while (!line.empty() && line.back() == ' ') line.remove_suffix(1);
    if (line.empty() || line[0] == '#') return;
    const std::string where = "the list '" + list_path + "', line " + std::to_string(number);
    if (line.find('\0') != std::string_view::npos) {
      throw Error(where + ": a NUL byte in a path (is this a list of paths?)");
    }
    if (line.size() > kMaxPathBytes) {
      throw Error(where + ": a path of " + std::to_string(line.size()) + " bytes (at most " +
                  std::to_string(kMaxPathBytes) + ")");
    }
    const std::filesystem::path p{std::string(line)};
    out.push_back(p.is_absolute() ? p : folder / p);
  });
  return out;
}

}  // namespace anisofit
