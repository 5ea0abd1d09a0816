// SPDX-License-Identifier: MIT
/// @file Thin wrappers of whole commands: geotrack.synth and geotrack.sweep run the program's
/// `synth` and `sweep` (cmd_synth.cpp, cmd_sweep.cpp, compiled into the module) in-process,
/// with the keyword options turned into the commands' own options.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "command.hpp"
#include "common.hpp"

namespace geotrack::python {

namespace {

/// The program's application with every command compiled into the module.
std::unique_ptr<CLI::App> command_app() {
  auto app = std::make_unique<CLI::App>("geotrack");
  app->require_subcommand(1);
  auto entries = cli::command_registry();
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& e : entries) e.setup(*app);
  return app;
}

/// The subcommand `name` of `app`. @throws ValueError when the module has no such command.
CLI::App* subcommand(CLI::App& app, const std::string& name) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    if (sub->get_name() == name) return sub;
  throw py::value_error("no command '" + name + "' in this module");
}

/// Runs `work` on a helper thread while the calling thread waits with the GIL released and checks
/// for Ctrl-C every 50 ms: on a signal the hook cancels the work at its next progress update
/// (from any of its threads) and the KeyboardInterrupt is raised once the work has stopped.
void run_interruptible(CallHook& hook, const std::function<void()>& work) {
  std::exception_ptr failure;
  std::optional<py::error_already_set> interrupt;
  {
    py::gil_scoped_release nogil;
    std::mutex mutex;
    std::condition_variable cv;
    bool done = false;
    std::thread t([&] {
      app::ScopedProgressHook scoped(&hook);
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard lock(mutex);
      done = true;
      cv.notify_all();
    });
    std::unique_lock lock(mutex);
    while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (!interrupt && PyErr_CheckSignals() != 0) {
          interrupt.emplace();
          hook.cancel();
        }
      }
      lock.lock();
    }
    lock.unlock();
    t.join();
  }
  if (interrupt) throw *interrupt;
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

void bind_commands(py::module_& m) {
  m.def(
      "_run_command",
      [](const std::string& name, const std::vector<std::string>& args, const py::object& progress, bool helper_thread,
         const py::kwargs& kwargs) {
        auto app = command_app();
        CLI::App* sub = subcommand(*app, name);
        std::vector<std::string> argv{name};
        argv.insert(argv.end(), args.begin(), args.end());
        const auto opts = option_tokens(*sub, kwargs, name);
        argv.insert(argv.end(), opts.begin(), opts.end());
        std::reverse(argv.begin(), argv.end());
        CallHook hook(progress);
        const auto parse = [&] {
          try {
            app->parse(argv);
          } catch (const CLI::ParseError& e) {
            throw py::value_error(name + "(): " + e.what());
          }
        };
        if (helper_thread) {
          run_interruptible(hook, parse);
        } else {
          py::gil_scoped_release nogil;
          app::ScopedProgressHook scoped(&hook);
          parse();
        }
      },
      py::arg("name"), py::arg("args"), py::arg("progress") = false, py::arg("helper_thread") = false,
      "Runs the geotrack command `name` in-process with `args` and the keyword options (the command's own names).");
  m.def(
      "_options_command",
      [](const std::string& name) {
        auto app = command_app();
        const CLI::App* sub = subcommand(*app, name);
        return option_table(*sub, {"scene", "out", "scenes", "threads", "compare", "plot"});
      },
      py::arg("name"));
  m.def(
      "_command_help",
      [](const std::string& name) {
        auto app = command_app();
        CLI::App* sub = subcommand(*app, name);
        return sub->help();
      },
      py::arg("name"), "The --help text of a command compiled into the module.");
}

}  // namespace geotrack::python
