// Every ```sh block of README.md and docs/guide.md, run in order in one bash per document
// (set -euo pipefail), in a scratch folder laid out like the repository: build/bin (the built
// kolsky), data (the shipped scenarios) and ../shared (the real recordings). A command that
// fails, or an output file a document names that is not written, fails the test, so the docs
// cannot drift from the code. ```bash blocks (the README's two scripts) are not run.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.h"

namespace kolsky::pipelines {
namespace {

namespace fs = std::filesystem;
using kolsky::testing::read_text_file;
using kolsky::testing::ScratchDir;
using kolsky::testing::source_dir;

// The ```sh blocks of a Markdown file, in order.
std::string sh_blocks(const fs::path& markdown) {
  std::istringstream in(read_text_file(markdown));
  std::string line, script;
  bool inside = false;
  int blocks = 0;
  while (std::getline(in, line)) {
    if (!inside && line == "```sh") {
      inside = true;
      ++blocks;
      script += "# block " + std::to_string(blocks) + "\n";
    } else if (inside && line.rfind("```", 0) == 0) {
      inside = false;
    } else if (inside) {
      script += line + "\n";
    }
  }
  EXPECT_FALSE(inside) << markdown << ": a ```sh block is not closed";
  return script;
}

// Runs the document's commands; returns the scratch repository root for the file checks.
void run_document(const std::string& doc, const ScratchDir& dir) {
  const fs::path shared_data = KOLSKY_SHARED_DATA_DIR;
  if (!fs::exists(shared_data / "real")) GTEST_SKIP() << "no " << shared_data << "/real";
  const fs::path root = dir / "kolsky";
  fs::create_directories(root / "build");
  fs::create_directory_symlink(fs::path(KOLSKY_BINARY).parent_path(), root / "build" / "bin");
  fs::create_directory_symlink(source_dir() / "data", root / "data");
  fs::create_directory_symlink(fs::canonical(shared_data).parent_path(), dir / "shared");
  const std::string script = sh_blocks(source_dir() / doc);
  ASSERT_FALSE(script.empty()) << doc << " has no ```sh block";
  kolsky::testing::write_text_file(dir / "commands.sh", script);
  const std::string command = "cd '" + root.string() + "' && bash -euo pipefail '" +
                              (dir / "commands.sh").string() + "' > '" + (dir / "log").string() +
                              "' 2>&1";
  const int status = std::system(command.c_str());
  EXPECT_EQ(status, 0) << doc << "'s commands failed; the last lines of their output:\n"
                       << [&] {
                            const std::string log = read_text_file(dir / "log");
                            return log.substr(log.size() > 4000 ? log.size() - 4000 : 0);
                          }();
}

TEST(DocCommands, Readme) {
  ScratchDir dir("doc_readme");
  run_document("README.md", dir);
  const fs::path root = dir / "kolsky";
  for (const char* out :
       {"shot.h5", "shot.csv", "shot.svg", "mask.png", "fields.h5", "fields-csv/frame_0002.csv",
        "fields.dic_0002.png", "my-lab.toml", "compare/report.html", "report/report.html"}) {
    EXPECT_TRUE(fs::exists(root / out)) << "README.md names " << out << ", not written";
  }
}

TEST(DocCommands, Guide) {
  ScratchDir dir("doc_guide");
  run_document("docs/guide.md", dir);
  const fs::path g = dir / "kolsky" / "guide";
  for (const char* out :
       {"shot.h5", "shot.csv", "shot.svg", "mask.png", "fields.h5", "fields.dic.xdmf",
        "fields-csv/frame_0001.csv", "fields-csv/cracks.csv", "fields.dic_0002.png", "my-lab.toml",
        "disc.toml", "shot.simulation.xdmf", "compare/report.html", "report/report.html"}) {
    EXPECT_TRUE(fs::exists(g / out)) << "docs/guide.md names " << out << ", not written";
  }
  EXPECT_FALSE(fs::exists(g / "too-big-a-step.h5")) << "a refused run wrote a case file";
}

}  // namespace
}  // namespace kolsky::pipelines
