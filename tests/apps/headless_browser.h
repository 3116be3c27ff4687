// A page opened in a real browser: Debian's headless Chromium (chromium-headless-shell, or chromium --headless;
// scripts/test.sh installs it) loads a file, runs its scripts and prints the DOM it ended with; what the page's
// scripts wrote on the console (errors included) comes on the browser's log, which is read back here.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace affctx::testing {

struct RenderedPage {
  bool ran = false;                          // the browser started and exited normally
  std::string dom;                           // document.documentElement.outerHTML after load
  std::vector<std::string> console_errors;   // uncaught exceptions and console.error lines
  std::string log;                           // the browser's whole log, for failure messages
};

// The browser's command, or "" when none is installed.
inline std::string headless_browser() {
  for (const char* candidate : {"chromium-headless-shell", "chromium"}) {
    const std::string probe = std::string("command -v ") + candidate + " >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0)
      return std::string(candidate) + (std::string(candidate) == "chromium" ? " --headless" : "");
  }
  return "";
}

// Lines of Chromium's log that report a script error of the page: "Uncaught ..." exceptions, and console.error
// calls (logged at the ERROR level), both tagged CONSOLE.
inline std::vector<std::string> console_errors_in(const std::string& log) {
  std::vector<std::string> errors;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.find("CONSOLE") != std::string::npos &&
        (line.find("Uncaught") != std::string::npos || line.find("ERROR:CONSOLE") != std::string::npos))
      errors.push_back(line);
  return errors;
}

inline RenderedPage render_page(const std::filesystem::path& html, const std::filesystem::path& scratch) {
  RenderedPage page;
  const std::string browser = headless_browser();
  if (browser.empty()) return page;
  std::filesystem::create_directories(scratch);
  const std::filesystem::path dom = scratch / "dom.html", log = scratch / "browser.log";
  // A profile of its own (tests run in parallel), no sandbox (CI runs as root), and the page's console on the log.
  const std::string command = browser + " --no-sandbox --disable-gpu --no-first-run --user-data-dir='" +
                              (scratch / "profile").string() + "' --enable-logging=stderr --v=0 --dump-dom 'file://" +
                              std::filesystem::absolute(html).string() + "' >'" + dom.string() + "' 2>'" +
                              log.string() + "'";
  const int status = std::system(command.c_str());
  page.ran = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  auto read = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  page.dom = read(dom);
  page.log = read(log);
  page.console_errors = console_errors_in(page.log);
  return page;
}

inline int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

}  // namespace affctx::testing
