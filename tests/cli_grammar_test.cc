// The command grammar every command follows (README "One grammar", app/conventions.h): JSON on
// stdout with --json and into a file with --json-out, results on stdout and notes and
// warnings on stderr, --quiet everywhere, '-' as a stream where one can serve, outputs whose
// extension names another format refused, and every member of the family (or a fit file)
// wherever a model is named.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/cli_test_util.h"

namespace anisofit::testing {
namespace {

const std::vector<std::string> kPoint = {"--theta-i", "30", "--phi-i", "0",
                                         "--theta-o", "30", "--phi-o", "180"};
const std::vector<std::string> kRender = {"--light", "60,0", "--view", "50,90", "--size", "16x16"};

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class Grammar : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    make_samples("s.csv");
    ASSERT_EQ(run({"fit", "s.csv", "--model", "takagi", "--json-out", "fit.json"}).exit_code, 0);
  }
};

// --json prints the command's document on stdout (and nothing else there); --json-out FILE
// writes the same document to FILE, and the text summary stays on stdout.
TEST_F(Grammar, JsonOnStdoutAndJsonOutIntoAFile) {
  const std::vector<std::vector<std::string>> commands = {
      {"fit", "s.csv", "--model", "lambert"},
      cat({"eval", "--model", "takagi"}, kPoint),
      {"synth", "--model", "takagi", "--design", "random", "--count", "50", "--seed", "2", "--out",
       "t.csv"},
      cat({"render", "--model", "takagi", "--out", "r.exr"}, kRender),
  };
  for (const std::vector<std::string>& command : commands) {
    const CommandResult printed = run(cat(command, {"--json"}));
    ASSERT_EQ(printed.exit_code, 0) << command[0] << ": " << printed.err;
    const nlohmann::json doc = nlohmann::json::parse(printed.out);  // stdout is the JSON alone
    const CommandResult written = run(cat(command, {"--json-out", "doc.json"}));
    ASSERT_EQ(written.exit_code, 0) << command[0] << ": " << written.err;
    const nlohmann::json file = nlohmann::json::parse(read_all(work() / "doc.json"));
    std::vector<std::string> doc_keys, file_keys;
    for (const auto& [k, v] : doc.items()) doc_keys.push_back(k);
    for (const auto& [k, v] : file.items()) file_keys.push_back(k);
    EXPECT_EQ(doc_keys, file_keys) << command[0];
    if (command[0] != "synth") {  // synth's results are its files: it has no summary
      EXPECT_FALSE(written.out.empty()) << command[0] << ": the summary stays on stdout";
    }
    EXPECT_FALSE(nlohmann::json::accept(written.out))
        << command[0] << ": with --json-out, stdout is the summary, not the JSON";
    // --json-out - is --json.
    const CommandResult dash = run(cat(command, {"--json-out", "-"}));
    ASSERT_EQ(dash.exit_code, 0) << dash.err;
    EXPECT_TRUE(nlohmann::json::accept(dash.out)) << command[0];
  }
}

// The old spelling `fit --json FILE` (and `stability --json FILE`) still writes FILE, with a
// warning that it is deprecated; `fit --json s.csv` still means the input.
TEST_F(Grammar, TheOldJsonFileSpellingStillWorksWithADeprecationWarning) {
  const CommandResult r = run({"fit", "s.csv", "--model", "lambert", "--json", "old.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("--json FILE is deprecated: write --json-out old.json"), std::string::npos)
      << r.err;
  EXPECT_EQ(nlohmann::json::parse(read_all(work() / "old.json"))["model"], "lambert");
  EXPECT_NE(r.out.find("parameters (+- standard error):"), std::string::npos) << r.out;

  const CommandResult first = run({"fit", "--json", "s.csv", "--model", "lambert"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(nlohmann::json::parse(first.out)["model"], "lambert");
  EXPECT_EQ(first.err.find("deprecated"), std::string::npos) << first.err;

  const CommandResult both =
      run({"fit", "s.csv", "--model", "lambert", "--json", "a.json", "--json-out", "b.json"});
  EXPECT_EQ(both.exit_code, 2) << both.err;
  EXPECT_FALSE(fs::exists(work() / "a.json") || fs::exists(work() / "b.json"));
}

// Results on stdout; notes ("wrote ...") and warnings on stderr; --quiet drops the notes and
// keeps the warnings.
TEST_F(Grammar, ResultsOnStdoutNotesAndWarningsOnStderr) {
  // A lambert fit of samples with a lobe warns (its residuals have structure).
  const CommandResult f = run({"fit", "s.csv", "--model", "lambert", "--json-out", "l.json"});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(f.out.find("warning:"), std::string::npos) << f.out;
  EXPECT_NE(f.err.find("warning:"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("wrote l.json"), std::string::npos) << f.err;
  EXPECT_NE(f.out.find("rmse"), std::string::npos) << f.out;
  const CommandResult fq =
      run({"fit", "s.csv", "--model", "lambert", "--json-out", "l.json", "--quiet"});
  EXPECT_EQ(fq.err.find("wrote"), std::string::npos) << fq.err;
  EXPECT_NE(fq.err.find("warning:"), std::string::npos) << fq.err;

  const std::vector<std::vector<std::string>> writers = {
      {"synth", "--model", "takagi", "--design", "random", "--count", "50", "--seed", "2", "--out",
       "t.csv"},
      {"eval", "--model", "takagi", "--samples", "s.csv", "--out", "e.csv"},
      {"tabulate", "fit.json", "--utia", "u.bin"},
      {"export", "fit.json", "--to", "explorer", "--out", "x.brdf"},
      cat({"render", "--model", "takagi", "--out", "r.exr"}, kRender),
  };
  for (const std::vector<std::string>& command : writers) {
    const CommandResult r = run(command);
    ASSERT_EQ(r.exit_code, 0) << command[0] << ": " << r.err;
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << command[0] << ": " << r.out;
    EXPECT_NE(r.err.find("wrote"), std::string::npos) << command[0] << ": " << r.err;
    const CommandResult q = run(cat(command, {"--quiet"}));
    ASSERT_EQ(q.exit_code, 0) << command[0] << ": " << q.err;
    EXPECT_EQ(q.err.find("wrote"), std::string::npos) << command[0] << ": " << q.err;
  }
}

// Every command takes --quiet.
TEST_F(Grammar, EveryCommandTakesQuiet) {
  for (const std::string command :
       {"eval", "synth", "fit", "compare", "render", "demo", "stability", "tabulate", "export"}) {
    const CommandResult r = run({"help", command});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("--quiet"), std::string::npos) << command << ":\n" << r.out;
  }
  const CommandResult help = run({"help"});
  EXPECT_NE(help.out.find("--json-out FILE writes it to FILE"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("Subcommands:"), std::string::npos) << "the root's help:\n" << help.out;
}

// '-' is standard output for an output a stream can carry, standard input for an input; a
// report folder refuses it with a sentence and nothing named '-' is made.
TEST_F(Grammar, DashIsAStreamWhereOneCanServe) {
  const CommandResult exr = run(cat({"render", "--model", "takagi", "--out", "-"}, kRender));
  ASSERT_EQ(exr.exit_code, 0) << exr.err;
  ASSERT_GE(exr.out.size(), 4u);
  EXPECT_EQ(exr.out.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));  // OpenEXR's magic
  EXPECT_NE(exr.err.find("highlight"), std::string::npos) << "the result moves to stderr";
  const CommandResult png =
      run(cat({"render", "--model", "takagi", "--out", "r.exr", "--png", "-"}, kRender));
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_EQ(png.out.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(run(cat({"render", "--model", "takagi", "--out", "-", "--json"}, kRender)).exit_code,
            1);

  const CommandResult brdf =
      run({"export", "-", "--to", "explorer", "--out", "-"}, (work() / "fit.json").string());
  ASSERT_EQ(brdf.exit_code, 0) << brdf.err;
  EXPECT_EQ(brdf.out.rfind("analytic", 0), 0u) << brdf.out.substr(0, 80);
  const CommandResult xml = run({"export", "fit.json", "--to", "mitsuba", "--out", "-"});
  ASSERT_EQ(xml.exit_code, 0) << xml.err;
  EXPECT_NE(xml.out.find("<bsdf"), std::string::npos);
  EXPECT_EQ(xml.out.find("GGX alpha_u"), std::string::npos) << "the loss table goes to stderr";
  EXPECT_NE(xml.err.find("GGX alpha_u"), std::string::npos) << xml.err;

  for (const std::string command : {"compare", "demo"}) {
    std::vector<std::string> args = {command};
    if (command == "compare") args.push_back("s.csv");
    const CommandResult r = run(cat(args, {"--out", "-"}));
    EXPECT_EQ(r.exit_code, 1) << command;
    EXPECT_NE(r.err.find("a report is a folder of files and cannot go to standard output"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(work() / "-")) << command;
  }
}

// An output whose extension names another format than the one written is refused before
// any work, and nothing is written; the extensions a command writes are honoured.
TEST_F(Grammar, AnOutputNamingAnotherFormatIsRefused) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      {{"eval", "--model", "takagi", "--samples", "s.csv", "--out", "y.alta"}, "y.alta"},
      {{"synth", "--model", "takagi", "--design", "random", "--count", "9", "--seed", "1", "--out",
        "y.exr"},
       "y.exr"},
      {{"fit", "s.csv", "--model", "lambert", "--json-out", "y.csv"}, "y.csv"},
      {{"tabulate", "fit.json", "--merl", "y.exr"}, "y.exr"},
      {{"tabulate", "fit.json", "--utia", "y.binary"}, "y.binary"},
      {{"export", "fit.json", "--to", "pbrt", "--out", "y.xml"}, "y.xml"},
      {{"export", "fit.json", "--to", "explorer", "--out", "y.pbrt"}, "y.pbrt"},
      {{"stability", "--seeds", "1", "--chart", "y.md"}, "y.md"},
      {cat({"render", "--model", "takagi", "--out", "y.png"}, kRender), "y.png"},
  };
  for (const auto& [command, file] : refused) {
    const CommandResult r = run(command);
    EXPECT_EQ(r.exit_code, 1) << command[0] << " " << file << ": " << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(work() / file)) << file;
  }
  ASSERT_EQ(run({"tabulate", "fit.json", "--utia", "ok.exr", "--merl", "ok.binary"}).exit_code, 0);
  EXPECT_EQ(read_all(work() / "ok.exr").substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
}

// eval, render, tabulate and export take every member of the family and a fit file as
// --model; an unknown model is a usage error (status 2) naming the accepted ones.
TEST_F(Grammar, EveryCommandTakesEveryModel) {
  for (const std::string model : {"lambert", "takagi-iso", "takagi", "ohira", "fit.json"}) {
    const std::vector<std::vector<std::string>> commands = {
        cat({"eval", "--model", model}, kPoint),
        cat({"render", "--model", model, "--out", "m.exr"}, kRender),
        {"tabulate", "--model", model, "--utia", "m.bin"},
        {"export", "--model", model, "--to", "explorer", "--out", "m.brdf"},
    };
    for (const std::vector<std::string>& command : commands) {
      const CommandResult r = run(command);
      EXPECT_EQ(r.exit_code, 0) << command[0] << " --model " << model << ": " << r.err;
    }
  }
  for (const std::vector<std::string>& command :
       {cat({"eval", "--model", "phong"}, kPoint),
        cat({"render", "--model", "phong", "--out", "m.exr"}, kRender),
        std::vector<std::string>{"tabulate", "--model", "phong", "--utia", "m.bin"},
        std::vector<std::string>{"export", "--model", "phong", "--to", "explorer", "--out",
                                 "m.brdf"},
        std::vector<std::string>{"synth", "--model", "phong", "--design", "grid", "--seed", "1",
                                 "--out", "p.csv"}}) {
    const CommandResult r = run(command);
    EXPECT_EQ(r.exit_code, 2) << command[0] << ": " << r.err;
    EXPECT_NE(r.err.find("unknown model 'phong': give lambert, takagi-iso, takagi, ohira, or a "
                         "fit file"),
              std::string::npos)
        << r.err;
  }
}

// A member is its lobe's model with its ties: takagi-iso is takagi with b = a (and refuses b),
// lambert is the diffuse term alone, and a fit file evaluates as its parameters do.
TEST_F(Grammar, MembersEvaluateAsTheirParametersSay) {
  const auto value = [&](const std::vector<std::string>& args) {
    const CommandResult r = run(cat(cat({"eval"}, args), cat(kPoint, {"--json"})));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out)["intensity"].get<double>();
  };
  EXPECT_DOUBLE_EQ(value({"--model", "takagi-iso", "--param", "a=0.2"}),
                   value({"--model", "takagi", "--param", "a=0.2", "--param", "b=0.2"}));
  EXPECT_DOUBLE_EQ(value({"--model", "lambert", "--param", "kd=0.3"}),
                   0.3 * std::cos(30.0 * M_PI / 180.0));
  const CommandResult b = run(cat({"eval", "--model", "takagi-iso", "--param", "b=0.2"}, kPoint));
  EXPECT_EQ(b.exit_code, 1);
  EXPECT_NE(b.err.find("takagi-iso has no parameter 'b'"), std::string::npos) << b.err;
  const nlohmann::json fit = nlohmann::json::parse(read_all(work() / "fit.json"));
  const auto p = [&](const char* name) { return fit["params"][name].dump(); };
  EXPECT_DOUBLE_EQ(value({"--model", "fit.json"}),
                   value({"--model", "takagi", "--param", "a=" + p("a"), "--param", "b=" + p("b"),
                          "--param", "c=" + p("c"), "--param", "ks=" + p("ks"), "--param",
                          "kd=" + p("kd"), "--param", "psi=" + p("psi")}));
  const CommandResult with_param =
      run(cat({"eval", "--model", "fit.json", "--param", "a=1"}, kPoint));
  EXPECT_EQ(with_param.exit_code, 1);
  EXPECT_NE(with_param.err.find("a fit file gives every parameter"), std::string::npos);
}

}  // namespace
}  // namespace anisofit::testing
