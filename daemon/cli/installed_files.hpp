#pragma once
// Where the files hilstation ships are: next to the binary in a build tree, or in the
// installed share folder (<prefix>/share/hilstation: config/, docs, firmware, console), found
// from the binary's own path so that an install under any prefix (or `dpkg -x` into a scratch
// root) finds its files.

#include <filesystem>
#include <optional>
#include <string>

namespace hilstation::daemon {

// The running executable (/proc/self/exe); "hilstation" when it cannot be read.
[[nodiscard]] std::filesystem::path self_binary();

// <exe dir>/../share/hilstation when it exists (an installed binary), else nothing.
[[nodiscard]] std::optional<std::filesystem::path> installed_share_dir();

// The console page (web/ with its npm packages installed): the source tree's, found from a build
// tree's binary (<source>/build/daemon/hilstation), or <share>/web; nothing when neither exists.
[[nodiscard]] std::optional<std::filesystem::path> console_page_dir();

// A session file as the user named it: the path when it exists; else, for a bare name
// ("rwa_orthogonal3" or "rwa_orthogonal3.toml"), the installed share folder's config/ file of
// that name. Throws std::invalid_argument naming every place it looked.
[[nodiscard]] std::filesystem::path resolve_session_file(const std::string& name);

}  // namespace hilstation::daemon
