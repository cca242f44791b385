// anisofit: fit anisotropic reflection models to measured reflectance.
#include <cstdio>
#include <exception>
#include <iostream>

#include "app/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App root{
      "anisofit: fit anisotropic reflection models (Takagi et al.'s microfacet "
      "ellipsoid, Ohira's intensity ellipsoid) to gonioreflectometer samples"};
  root.set_version_flag("--version", std::string("anisofit ") + ANISOFIT_VERSION);
  root.require_subcommand(1);
  anisofit::app::register_eval(root);
  anisofit::app::register_synth(root);
  anisofit::app::register_fit(root);
  anisofit::app::register_compare(root);
  anisofit::app::register_render(root);
  anisofit::app::register_demo(root);
  anisofit::app::register_stability(root);
  anisofit::app::register_tabulate(root);
  anisofit::app::register_export(root);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return root.exit(e);
  } catch (const anisofit::Error& e) {
    std::cerr << "anisofit: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "anisofit: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
