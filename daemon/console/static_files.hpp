#pragma once
// The console page's files (docs/console.md): a request path resolved inside the web root, never
// outside it (no "..", no escape through a link), with the content type a browser needs (an ES
// module must come as JavaScript).

#include <filesystem>
#include <string>
#include <string_view>

namespace hilstation::daemon {

struct StaticFile {
  std::filesystem::path path;
  std::string content_type;
  unsigned status = 200;  // 400 or 404 with `error` when there is no file to send
  std::string error;
};

// `url_path` as in the request line ("/", "/src/app.js", %-escaped); "/" and folders give their
// index.html.
[[nodiscard]] StaticFile resolve_static_file(const std::filesystem::path& root, std::string_view url_path);

[[nodiscard]] std::string content_type_of(const std::filesystem::path& file);

}  // namespace hilstation::daemon
