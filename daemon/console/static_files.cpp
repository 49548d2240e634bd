#include "daemon/console/static_files.hpp"

#include <array>
#include <system_error>
#include <utility>

#include "daemon/console/console_api.hpp"

namespace hilstation::daemon {

namespace fs = std::filesystem;

std::string content_type_of(const fs::path& file) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 13> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
      {".woff", "font/woff"},
      {".woff2", "font/woff2"},
      {".ttf", "font/ttf"},
  }};
  const std::string ext = file.extension().string();
  for (const auto& [e, type] : kTypes) {
    if (e == ext) return std::string(type);
  }
  return "application/octet-stream";
}

StaticFile resolve_static_file(const fs::path& root, std::string_view url_path) {
  // The query string has already gone; "%2e%2e" is decoded before the segments are checked.
  const auto decoded = parse_query("p=" + std::string(url_path));
  if (!decoded || decoded->count("p") == 0) return {{}, {}, 400, "malformed path"};
  const std::string path = decoded->at("p");
  if (path.empty() || path.front() != '/' || path.find('\0') != std::string::npos ||
      path.find('\\') != std::string::npos) {
    return {{}, {}, 400, "malformed path"};
  }
  fs::path relative;
  for (std::size_t from = 1; from <= path.size();) {
    const std::size_t slash = std::min(path.find('/', from), path.size());
    const std::string segment = path.substr(from, slash - from);
    from = slash + 1;
    if (segment.empty() || segment == ".") continue;
    if (segment == "..") return {{}, {}, 400, "\"..\" is not allowed in a path"};
    relative /= segment;
  }
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return {{}, {}, 404, "the web root " + root.string() + " does not exist"};
  fs::path file = fs::weakly_canonical(base / relative, ec);
  if (!ec && fs::is_directory(file, ec)) file /= "index.html";
  // A link inside the root that points out of it is refused like "..".
  const auto [root_end, _] = std::mismatch(base.begin(), base.end(), file.begin(), file.end());
  if (ec || root_end != base.end()) return {{}, {}, 404, "not found: " + path};
  if (!fs::is_regular_file(file, ec)) return {{}, {}, 404, "not found: " + path};
  return {file, content_type_of(file), 200, {}};
}

}  // namespace hilstation::daemon
