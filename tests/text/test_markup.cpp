// text::escape (common/include/demla/text/markup.hpp): the three kinds of markup, character by
// character against their definitions.
#include "demla/text/markup.hpp"

#include <gtest/gtest.h>

#include <string>

using demla::text::escape;
using demla::text::Markup;

TEST(Markup, TheFiveCharactersAreEntitiesInEveryKind) {
  const std::string in = "a<b>&\"c'";
  EXPECT_EQ(escape(in, Markup::xml_text), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(escape(in, Markup::xml_strict), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(escape(in, Markup::html), "a&lt;b&gt;&amp;&quot;c&#39;");
}

TEST(Markup, OnlyStrictXmlWritesWhitespaceAsReferencesAndControlsAsQuestionMarks) {
  const std::string in = std::string("x\ty\nz\r") + '\x01' + "\xc3\xa9";  // tab, newline, CR, SOH, UTF-8 e-acute
  EXPECT_EQ(escape(in, Markup::xml_strict), "x&#9;y&#10;z&#13;?\xc3\xa9");
  EXPECT_EQ(escape(in, Markup::xml_text), in);
  EXPECT_EQ(escape(in, Markup::html), in);
  EXPECT_EQ(escape("", Markup::html), "");
}
