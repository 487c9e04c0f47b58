#pragma once
// Text escaped for markup, one function for the project's three kinds:
//   xml_text: & < > " ' as &amp; &lt; &gt; &quot; &apos; (XDMF files);
//   xml_strict: the same, and tab, newline and carriage return as &#9; &#10; &#13; (they
//     survive in attribute values); other control characters, which XML 1.0 cannot hold, as
//     '?' (JUnit files; invalid UTF-8 passes through);
//   html: & < > " ' as &amp; &lt; &gt; &quot; &#39; (the report's pages).
#include <string>
#include <string_view>

namespace demla::text {

enum class Markup { xml_text, xml_strict, html };

inline std::string escape(std::string_view s, Markup m) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; continue;
      case '<': out += "&lt;"; continue;
      case '>': out += "&gt;"; continue;
      case '"': out += "&quot;"; continue;
      case '\'': out += m == Markup::html ? "&#39;" : "&apos;"; continue;
      default: break;
    }
    if (m == Markup::xml_strict) {
      if (c == '\n') {
        out += "&#10;";
      } else if (c == '\r') {
        out += "&#13;";
      } else if (c == '\t') {
        out += "&#9;";
      } else {
        out += static_cast<unsigned char>(c) < 0x20 ? '?' : c;
      }
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace demla::text
