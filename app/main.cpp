// main.cpp — flowstep's entry point: subcommand dispatch.
//   flowstep                 opens the viewer on the bundled models (same as `flowstep view`)
//   flowstep <command> ...   see `flowstep --help`
#include "app/commands.h"
#include "flow/core/error.h"

#ifdef FLOWSTEP_HAS_VIEWER
#include "engine/capture.h"
#endif

#include <cstdio>
#include <exception>
#include <new>

int main(int argc, char** argv) {
  CLI::App root{"flowstep — graph-based normalizing-flow motion synthesis (MoGlow, SMG, STMG)"};
  root.require_subcommand(0, 1);
  app::add_import_command(root);
  app::add_metrics_command(root);
  app::add_dataset_command(root);
  app::add_export_command(root);
  app::add_view_command(root);
  app::add_eval_command(root);
  app::add_generate_command(root);
  app::add_reconstruct_command(root);
  app::add_score_command(root);
  app::add_convert_command(root);
  app::add_edit_command(root);

  try {
    root.parse(argc, argv);
    if (root.get_subcommands().empty()) {
#ifdef FLOWSTEP_HAS_VIEWER
      app::run_default_view();
#else
      std::fputs(root.help().c_str(), stdout);
#endif
    }
  } catch (const CLI::ParseError& e) {
    return root.exit(e);
  } catch (const flow::Error& e) {
    // Readers quote at most kMaxQuotedBytes of any input; this is the last guard for one clean line.
    std::fprintf(stderr, "flowstep: error: %s\n",
                 flow::escape_bytes(std::string_view(e.what()).substr(0, 8192)).c_str());
    return 1;
#ifdef FLOWSTEP_HAS_VIEWER
  } catch (const engine::CaptureError& e) {  // a recording that could not be written: the user's to fix
    std::fprintf(stderr, "flowstep: error: %s\n", flow::library_text(e.what()).c_str());
    return 1;
#endif
  } catch (const std::bad_alloc&) {  // the readers' budgets should make this unreachable from any input
    std::fprintf(stderr, "flowstep: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flowstep: internal error: %s\n", flow::escape_bytes(e.what()).c_str());
    return 2;
  }
  return 0;
}
