// The console page's files: inside the web root only, with the types a browser needs.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "daemon/console/static_files.hpp"
#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

namespace fs = std::filesystem;

TEST(StaticFiles, ServesTheIndexAndModulesAsJavaScript) {
  const test::ScratchDir dir("static-files");
  const fs::path root = dir.path() / "web";
  fs::create_directories(root / "src");
  std::ofstream(root / "index.html") << "<html></html>";
  std::ofstream(root / "src" / "app.js") << "export {}";
  const StaticFile index = resolve_static_file(root, "/");
  EXPECT_EQ(index.status, 200u) << index.error;
  EXPECT_EQ(index.path.filename(), "index.html");
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  const StaticFile app = resolve_static_file(root, "/src/app.js");
  EXPECT_EQ(app.status, 200u) << app.error;
  EXPECT_EQ(app.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(resolve_static_file(root, "/src/").status, 404u);  // a folder without an index
  EXPECT_EQ(resolve_static_file(root, "/missing.js").status, 404u);
}

TEST(StaticFiles, NothingOutsideTheRoot) {
  const test::ScratchDir dir("static-files");
  const fs::path root = dir.path() / "web";
  fs::create_directories(root);
  std::ofstream(dir.path() / "secret.txt") << "no";
  fs::create_symlink(dir.path() / "secret.txt", root / "link.txt");
  for (const char* path : {"/../secret.txt", "/%2e%2e/secret.txt", "/a/../../secret.txt",
                           "/..%2fsecret.txt", "relative", "/bad%zz", "/a\\b"}) {
    const StaticFile f = resolve_static_file(root, path);
    EXPECT_NE(f.status, 200u) << path;
    EXPECT_TRUE(f.path.empty()) << path;
  }
  EXPECT_EQ(resolve_static_file(root, "/link.txt").status, 404u);  // a link out of the root
}

}  // namespace
}  // namespace hilstation::daemon
