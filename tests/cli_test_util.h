// Running the built anisofit binary as a user runs it, in a fresh temporary folder, and
// reading back its exit status, standard output and standard error.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace anisofit::testing {

namespace fs = std::filesystem;

inline std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string shell_quoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs the binary with `args` in `cwd` (with `stdin_file` as its input, if given); stdout and
// stderr are captured in files of `scratch`. A positive `address_space_kb` limits the
// binary's virtual memory (ulimit -v), so that an allocation beyond it fails.
inline CommandResult run_cli(const std::vector<std::string>& args, const fs::path& cwd,
                             const fs::path& scratch, const std::string& stdin_file = "",
                             long address_space_kb = 0) {
  std::string shell = "cd " + shell_quoted(cwd.string()) + " && ";
  if (address_space_kb > 0) shell += "ulimit -v " + std::to_string(address_space_kb) + " && ";
  shell += shell_quoted(ANISOFIT_BINARY);
  for (const std::string& a : args) shell += " " + shell_quoted(a);
  if (!stdin_file.empty()) shell += " < " + shell_quoted(stdin_file);
  shell += " > " + shell_quoted((scratch / "stdout").string()) + " 2> " +
           shell_quoted((scratch / "stderr").string());
  const int status = std::system(shell.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_all(scratch / "stdout");
  r.err = read_all(scratch / "stderr");
  return r;
}

// Decodes RFC 4648 base64 up to the first character outside the alphabet ('=' padding, or
// the quote that ends a data: URI).
inline std::vector<unsigned char> base64_decode(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<unsigned char> out;
  unsigned buffer = 0;
  int bits = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) break;
    buffer = (buffer << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((buffer >> bits) & 0xff));
    }
  }
  return out;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "anisofit-cli-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs the binary in dir_/work with the given arguments (and `stdin_file` as its input).
  CommandResult run(const std::vector<std::string>& args, const std::string& stdin_file = "") {
    return run_cli(args, dir_ / "work", dir_, stdin_file);
  }
  // The same with the binary's virtual memory limited to `address_space_kb` (ulimit -v).
  CommandResult run_limited(const std::vector<std::string>& args, long address_space_kb) {
    return run_cli(args, dir_ / "work", dir_, "", address_space_kb);
  }

  nlohmann::json eval_json(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"eval"};
    all.insert(all.end(), args.begin(), args.end());
    all.push_back("--json");
    const CommandResult r = run(all);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }

  fs::path work() const { return dir_ / "work"; }
  fs::path root() const { return dir_; }

  // A small sample file made by synth (model T, 200 random samples, 1% noise), in work().
  void make_samples(const std::string& name, int seed = 1) {
    const CommandResult r = run(
        {"synth",   "--model", "takagi",  "--param",     "a=0.05",  "--param", "b=0.2",
         "--param", "c=1",     "--param", "ks=0.5",      "--param", "kd=0.1",  "--design",
         "random",  "--count", "200",     "--noise-rel", "0.01",    "--seed",  std::to_string(seed),
         "--out",   name});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

 private:
  fs::path dir_;
};

}  // namespace anisofit::testing
