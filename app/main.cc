// anisofit: fit anisotropic reflection models to measured reflectance.
//
// Exit status (README "Exit status"): 0 success; 1 an error the user can fix (a file, a
// parameter, a failed fit, memory exhausted: "out of memory: could not allocate 2.4 GB for
// the table of 'x.binary'" where the size is known, core/memory.h, and a sentence without
// it otherwise), with one "anisofit: error: ..." line; 2 a usage error (unknown
// command or option, a missing or malformed option value), with "anisofit CMD: error: ..." and
// the nearest command or option for a typo; 3 an internal error (a bug: please report it).
// A fatal signal removes the run's temporary files first (io/cleanup.h).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/conventions.h"
#include "core/error.h"
#include "core/memory.h"
#include "io/cleanup.h"

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1u : 0u)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The candidate nearest to `word`, if it is near enough to be a typo of it.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) best = c, best_distance = d;
  }
  return best;
}

std::vector<std::string> command_names(const CLI::App& root) {
  std::vector<std::string> names;
  for (const CLI::App* sub : root.get_subcommands([](const CLI::App*) { return true; })) {
    names.push_back(sub->get_name());
  }
  return names;
}

std::vector<std::string> option_names(const CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : cmd.get_options()) {
    for (const std::string& n : opt->get_lnames()) names.push_back("--" + n);
  }
  return names;
}

// Words of the command line that name no command (before one) or no option of `cmd`.
std::string typo_hint(const CLI::App& root, const CLI::App* cmd, int argc, char** argv) {
  if (cmd == nullptr) {
    for (int k = 1; k < argc; ++k) {
      const std::string word = argv[k];
      if (word.empty() || word[0] == '-') continue;
      const std::string near = nearest(word, command_names(root));
      return "unknown command '" + word + "'" +
             (near.empty() ? std::string() : "; did you mean '" + near + "'?");
    }
    return "";
  }
  const std::vector<std::string> names = option_names(*cmd);
  for (int k = 1; k < argc; ++k) {
    std::string word = argv[k];
    if (word.rfind("--", 0) != 0 || word == "--") continue;
    word = word.substr(0, word.find('='));
    if (std::find(names.begin(), names.end(), word) != names.end()) continue;
    const std::string near = nearest(word, names);
    return "unknown option '" + word + "'" +
           (near.empty() ? std::string() : "; did you mean '" + near + "'?");
  }
  return "";
}

const CLI::App* selected_command(const CLI::App& root) {
  const std::vector<CLI::App*> parsed = root.get_subcommands();
  return parsed.empty() ? nullptr : parsed.front();
}

// Usage errors: one line, status 2, whatever CLI11's own code.
int usage_error(const CLI::App& root, const CLI::ParseError& e, int argc, char** argv) {
  const CLI::App* cmd = selected_command(root);
  const std::string prefix = cmd == nullptr ? "anisofit" : "anisofit " + cmd->get_name();
  std::string message = e.what();
  const std::string hint = typo_hint(root, cmd, argc, argv);
  const bool extras = dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr;
  const bool no_command = cmd == nullptr && dynamic_cast<const CLI::RequiredError*>(&e) != nullptr;
  if ((extras || no_command) && !hint.empty()) message = hint;
  std::cerr << prefix << ": error: " << message << "\n"
            << "Run '"
            << (cmd == nullptr ? std::string("anisofit --help")
                               : "anisofit help " + cmd->get_name())
            << "' for the options.\n";
  return 2;
}

void register_help(CLI::App& root) {
  auto* cmd = root.add_subcommand("help", "Show the help of a command: anisofit help CMD");
  auto name = std::make_shared<std::string>();
  cmd->add_option("command", *name, "the command");
  cmd->callback([&root, cmd, name] {
    if (name->empty()) {
      // root.help() would show the help of the selected subcommand, this one.
      std::cout << root.get_formatter()->make_help(&root, "anisofit", CLI::AppFormatMode::Normal);
      return;
    }
    for (const CLI::App* sub : root.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->get_name() == *name && sub != cmd) {
        std::cout << sub->help();
        return;
      }
    }
    const std::string near = nearest(*name, command_names(root));
    throw CLI::ValidationError("help", "unknown command '" + *name + "'" +
                                           (near.empty() ? "" : "; did you mean '" + near + "'?"));
  });
}

}  // namespace

int main(int argc, char** argv) {
  anisofit::keep_freed_memory();  // before any thread starts
  anisofit::install_cleanup_handlers();
  CLI::App root{
      "anisofit: fit anisotropic reflection models (Takagi et al.'s microfacet "
      "ellipsoid, Ohira's intensity ellipsoid) to gonioreflectometer samples"};
  root.set_version_flag("--version", std::string("anisofit ") + ANISOFIT_VERSION);
  root.require_subcommand(1);
  root.footer(anisofit::app::kGrammar);
  anisofit::app::register_eval(root);
  anisofit::app::register_synth(root);
  anisofit::app::register_fit(root);
  anisofit::app::register_compare(root);
  anisofit::app::register_render(root);
  anisofit::app::register_demo(root);
  anisofit::app::register_stability(root);
  anisofit::app::register_tabulate(root);
  anisofit::app::register_export(root);
  register_help(root);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help, --version
    return usage_error(root, e, argc, argv);
  } catch (const anisofit::Error& e) {
    std::cerr << "anisofit: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    // An allocation whose size was not known where it failed (core/memory.h names the others).
    std::cerr << "anisofit: error: out of memory: the input or the options ask for more memory "
                 "than this machine has (try fewer samples, a smaller --size or fewer "
                 "--threads)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "anisofit: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
