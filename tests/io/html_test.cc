// Tests for cascade::io's HTML pieces: base64 (RFC 4648's test vectors, and every byte
// value), data URIs and escaping.
#include "cascade/io/html.h"

#include <gtest/gtest.h>

#include <string>

namespace cascade::io {
namespace {

TEST(Base64Test, EncodesTheRfc4648Vectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
}

// Binary files (PNG, MP4) hold every byte value, including NUL and the high bytes that a
// signed char would turn negative.
TEST(Base64Test, EncodesEveryByteValue) {
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes += static_cast<char>(i);
  const std::string encoded = Base64Encode(bytes);
  EXPECT_EQ(encoded.size(), 344u);  // ceil(256 / 3) * 4.
  EXPECT_EQ(encoded.substr(0, 8), "AAECAwQF");
  EXPECT_EQ(encoded.substr(encoded.size() - 8), "/P3+/w==");
  EXPECT_EQ(Base64Encode(std::string("\xff\xfe\x00", 3)), "//4A");
}

TEST(DataUriTest, PrefixesTheMimeType) {
  EXPECT_EQ(DataUri("image/png", "foo"), "data:image/png;base64,Zm9v");
  EXPECT_EQ(DataUri("video/mp4", ""), "data:video/mp4;base64,");
}

TEST(HtmlEscapeTest, EscapesMarkupAndQuotes) {
  EXPECT_EQ(HtmlEscape("a < b && c > \"d\" 'e'"), "a &lt; b &amp;&amp; c &gt; &quot;d&quot; &#39;e&#39;");
  EXPECT_EQ(HtmlEscape("policies/cassie.json"), "policies/cassie.json");
  EXPECT_EQ(HtmlEscape(""), "");
}

}  // namespace
}  // namespace cascade::io
