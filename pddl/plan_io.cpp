// Plans in the IPC text format that Fast Downward writes (sas_plan) and VAL reads.
#include <cctype>
#include <fstream>
#include <sstream>

#include "pddl/pddl.h"

namespace affctx::pddl {

std::string PlanStep::text() const {
  std::string out = "(" + action;
  for (const std::string& a : args) out += " " + a;
  return out + ")";
}

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

std::string to_ipc(const Plan& plan) {
  std::string out;
  for (const PlanStep& step : plan.steps) out += lower(step.text()) + "\n";
  return out + "; cost = " + std::to_string(plan.cost()) + " (unit cost)\n";
}

Plan parse_ipc(const std::string& text, const std::string& source) {
  Plan plan;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t comment = line.find(';');
    if (comment != std::string::npos) line.resize(comment);
    size_t i = 0;
    auto skip_space = [&] {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    };
    auto fail = [&](const std::string& message) {
      throw ParseError(source, number, int(i) + 1, message);
    };
    skip_space();
    if (i == line.size()) continue;
    // VAL also accepts time-stamped steps, "0.000: (pick knife) [1.000]"; the stamp carries no meaning here.
    if (std::isdigit(static_cast<unsigned char>(line[i]))) {
      while (i < line.size() && (std::isdigit(static_cast<unsigned char>(line[i])) || line[i] == '.')) ++i;
      skip_space();
      if (i == line.size() || line[i] != ':') fail("expected ':' after the step's time stamp");
      ++i;
      skip_space();
    }
    if (i == line.size() || line[i] != '(') fail("expected a step '(action arg ...)'");
    ++i;
    std::vector<std::string> words;
    while (true) {
      skip_space();
      if (i == line.size()) fail("missing ')' at the end of the step");
      if (line[i] == ')') break;
      if (line[i] == '(') fail("unexpected '(' inside a step");
      const size_t from = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i])) && line[i] != '(' && line[i] != ')')
        ++i;
      words.push_back(lower(line.substr(from, i - from)));
    }
    if (words.empty()) fail("empty step '()'");
    ++i;
    skip_space();
    if (i < line.size() && line[i] == '[') {  // VAL's duration
      const size_t close = line.find(']', i);
      if (close == std::string::npos) fail("missing ']' after the duration");
      i = close + 1;
      skip_space();
    }
    if (i != line.size()) fail("unexpected text after the step");
    PlanStep step;
    step.action = words[0];
    step.args.assign(words.begin() + 1, words.end());
    plan.steps.push_back(std::move(step));
  }
  return plan;
}

Plan read_plan(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read plan file '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_ipc(text.str(), path.string());
}

}  // namespace affctx::pddl
