#include "schema_doc.hpp"

#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace msfam::io::testing {

namespace {
/// `/a/{x, y}` -> `/a/x`, `/a/y` (each back-quoted).
std::string expand_braces(const std::string& line) {
  static const std::regex brace("`([^`{}]*)\\{([^`{}]*)\\}`");
  std::string out;
  auto begin = std::sregex_iterator(line.begin(), line.end(), brace);
  std::size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out += line.substr(last, static_cast<std::size_t>(m.position()) - last);
    std::stringstream names(m[2].str());
    std::string name;
    bool first = true;
    while (std::getline(names, name, ',')) {
      name.erase(0, name.find_first_not_of(' '));
      name.erase(name.find_last_not_of(' ') + 1);
      out += (first ? "`" : ", `") + m[1].str() + name + "`";
      first = false;
    }
    last = static_cast<std::size_t>(m.position() + m.length());
  }
  return out + line.substr(last);
}
}  // namespace

SchemaDoc::SchemaDoc(const std::string& name) {
  const std::string path = std::string(MSFAM_SCHEMA_DIR) + "/" + name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line, group, paragraph;
  auto flush = [&] {
    if (!paragraph.empty()) units_.push_back({group, expand_braces(paragraph)});
    paragraph.clear();
  };
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      flush();
      const std::string heading = line.substr(3);
      group = heading.rfind('/', 0) == 0 ? heading.substr(0, heading.find(' ')) : "";
    } else if (line.rfind('|', 0) == 0) {
      // a table row: names, shape and type cells; the meaning (last cell) may name other
      // datasets, so it is left out
      flush();
      const auto meaning = line.find_last_of('|', line.size() >= 2 ? line.size() - 2 : 0);
      units_.push_back({group, expand_braces(line.substr(0, meaning))});
    } else if (line.find_first_not_of(' ') == std::string::npos) {
      flush();
    } else {
      paragraph += " " + line;
    }
  }
  flush();
}

std::optional<std::string> SchemaDoc::type_of(const std::string& path) const {
  static const std::regex type_word("\\b(double|int64|uint8|string)\\b");
  for (const auto& u : units_) {
    std::vector<std::string> names{"`" + path + "`"};
    if (!u.group.empty() && path.rfind(u.group + "/", 0) == 0) names.push_back("`" + path.substr(u.group.size() + 1) + "`");
    for (const auto& name : names) {
      const auto at = u.text.find(name);
      if (at == std::string::npos) continue;
      std::smatch m;
      const std::string rest = u.text.substr(at + name.size());
      if (std::regex_search(rest, m, type_word)) return m[1].str();
    }
  }
  return std::nullopt;
}

}  // namespace msfam::io::testing
