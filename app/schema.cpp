#include "app/schema.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <vector>

#include "app/scenario.hpp"
#include "core/base/choice.hpp"

namespace roughscan::app {

namespace {

using core::IsDoubleArray;  // core/base/config_schema.hpp

std::string Number10(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Markdown table cells may not contain a bare '|'.
std::string Cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// Appended piece by piece: GCC 12 warns (-Wrestrict, a known false positive of
// `"literal" + std::string&&` inlined at -O3) on the one-expression form.
std::string Code(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '`';
  out += text;
  out += '`';
  return out;
}

// The type, default and allowed values of one field, as table cells.
template <class T>
void Describe(const T& value, const core::FieldSpec& spec, std::string& type, std::string& def,
              std::string& allowed) {
  std::vector<std::string> rules;
  const auto range = [&] {
    if (std::isfinite(spec.min))
      rules.push_back((spec.min_exclusive ? "> " : ">= ") + Number10(spec.min));
    if (std::isfinite(spec.max))
      rules.push_back((spec.max_exclusive ? "< " : "<= ") + Number10(spec.max));
  };
  const auto items = [&] {
    if (spec.max_items != std::numeric_limits<std::size_t>::max())
      rules.push_back(std::to_string(spec.min_items) + " to " + std::to_string(spec.max_items) +
                      " items");
    else if (spec.min_items > 0)
      rules.push_back("at least " + std::to_string(spec.min_items) + " items");
  };
  if constexpr (std::is_same_v<T, bool>) {
    type = "boolean";
    def = Code(value ? "true" : "false");
  } else if constexpr (std::is_same_v<T, double>) {
    type = "number";
    def = Code(Number10(value));
    range();
  } else if constexpr (std::is_integral_v<T>) {
    type = "integer";
    def = Code(std::to_string(value));
    if (std::is_unsigned_v<T> && !std::isfinite(spec.min)) rules.push_back(">= 0");
    range();
  } else if constexpr (std::is_same_v<T, std::string>) {
    type = spec.is_path ? "path" : "string";
    def = value.empty() ? std::string("(empty)") : Code(value);
    if (!spec.choices.empty()) {
      std::string choices;
      std::string_view rest = spec.choices;
      while (true) {
        const auto bar = rest.find('|');
        std::string choice(rest.substr(0, bar));
        if (!choice.empty() && choice.back() == '*') {
          choice.pop_back();
          choice += "...";
        }
        choices += (choices.empty() ? "" : ", ") + Code(choice);
        if (bar == std::string_view::npos) break;
        rest = rest.substr(bar + 1);
      }
      rules.push_back("one of " + choices);
    }
    if (spec.is_path) rules.push_back("relative to the scenario file; must exist when set");
  } else if constexpr (core::Choice<T>) {
    // A choice enum: its spellings come from its name table.
    type = "string";
    def = Code(std::string(core::ChoiceName(value)));
    std::string choices;
    for (const auto& entry : ChoiceNames(T{}))
      choices += (choices.empty() ? "" : ", ") + Code(std::string(entry.name));
    rules.push_back("one of " + choices);
  } else if constexpr (std::is_same_v<T, std::vector<double>> || IsDoubleArray<T>::value) {
    type = IsDoubleArray<T>::value ? "[" + std::to_string(value.size()) + " numbers]"
                                   : std::string("list of numbers");
    std::string list;
    for (double v : value) list += (list.empty() ? "" : ", ") + Number10(v);
    def = Code("[" + list + "]");
    range();
    if (!rules.empty()) rules.back() += " each";
    if constexpr (!IsDoubleArray<T>::value) items();
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    type = "list of strings";
    std::string list;
    for (const auto& v : value) list += (list.empty() ? "" : ", ") + v;
    def = Code("[" + list + "]");
    items();
  } else {
    static_assert(sizeof(T) == 0, "unsupported scenario field type");
  }
  for (std::size_t i = 0; i < rules.size(); ++i) allowed += (i ? ", " : "") + rules[i];
}

// One table per section, in the order VisitFields lists them (depth first).
struct SectionDoc {
  std::string path;  // dotted; "" for the top level
  std::string doc;
  bool list = false;
  std::vector<std::string> rows;
};

class SchemaWriter {
 public:
  SchemaWriter(std::vector<SectionDoc>& sections, std::size_t index)
      : sections_(sections), index_(index) {}

  template <class T>
  void Field(std::string_view key, T& value, const core::FieldSpec& spec) {
    std::string type, def, allowed;
    Describe(value, spec, type, def, allowed);
    const std::string dotted = Dotted(key);
    sections_[index_].rows.push_back("| " + Code(dotted) + " | " + Cell(type) + " | " +
                                     Cell(spec.unit) + " | " + Cell(def) + " | " + Cell(allowed) +
                                     " | " + Cell(spec.doc) + " |");
  }

  template <class S>
  void Section(std::string_view key, S& sub, std::string_view doc) {
    const std::string dotted = Dotted(key);
    sections_[index_].rows.push_back("| " + Code(dotted) + " | section | | | | " + Cell(doc) +
                                     " (see below) |");
    Add(dotted, std::string(doc), false, sub);
  }

  template <class S>
  void List(std::string_view key, std::vector<S>& /*items*/, std::string_view doc) {
    const std::string dotted = Dotted(key);
    sections_[index_].rows.push_back("| " + Code(dotted) + " | list of maps | | `[]` | | " +
                                     Cell(doc) + " (items below) |");
    S item{};
    Add(dotted + ".N", std::string(doc), true, item);
  }

  template <class S>
  void Add(const std::string& path, const std::string& doc, bool list, S& s) {
    sections_.push_back({path, doc, list, {}});
    SchemaWriter sub(sections_, sections_.size() - 1);
    s.VisitFields(sub);
  }

 private:
  std::string Dotted(std::string_view key) const {
    const std::string& p = sections_[index_].path;
    return p.empty() ? std::string(key) : p + "." + std::string(key);
  }

  std::vector<SectionDoc>& sections_;
  std::size_t index_;
};

}  // namespace

std::string ScenarioSchemaMarkdown() {
  std::vector<SectionDoc> sections;
  Scenario defaults;
  SchemaWriter top(sections, 0);
  sections.push_back({"", "", false, {}});
  defaults.VisitFields(top);

  std::ostringstream out;
  out << "# Scenario files\n\n"
      << "<!-- Generated by `roughscan schema` from the code (Scenario::VisitFields); do not "
         "edit.\n     Regenerate: build/app/roughscan schema > docs/scenarios.md -->\n\n"
      << "A scenario is a YAML map. Every key is optional; a key left out keeps the default "
         "below.\nUnknown keys, wrong types and values out of range are errors that name the "
         "file, line,\ncolumn and key (exit code 2). On the command line, `--set KEY=VALUE` "
         "sets any key below by\nits dotted path with the same checks (`--set "
         "lighting.sun.irradiance_w_m2=800`,\n`--set processing.scales_m=[0.02,0.1]`, `--set "
         "terrain.regions.0.surface=grass`), and\n`--seed N`, `--frames N`, `--backend B` "
         "set `seed`, `frames`, `backend`.\n\n"
      << "Units are SI with the unit in the name; angles are degrees in scenario files "
         "(`_deg`).\nRelative paths are relative to the scenario file (to the working "
         "directory when given\nwith `--set`).\n";
  for (const auto& section : sections) {
    out << "\n## " << (section.path.empty() ? std::string("Top level") : Code(section.path))
        << "\n\n";
    if (!section.doc.empty()) {
      std::string doc = section.doc;
      doc[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(doc[0])));
      out << doc << (section.list ? "; each item of the list is a map with these keys" : "")
          << ".\n\n";
    }
    out << "| key | type | unit | default | allowed | meaning |\n"
        << "| --- | --- | --- | --- | --- | --- |\n";
    for (const auto& row : section.rows) out << row << "\n";
  }
  return out.str();
}

}  // namespace roughscan::app
