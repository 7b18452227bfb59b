#include "core/utf8.h"

#include <gtest/gtest.h>

namespace hdrvr {
namespace {

TEST(Utf8, ValidTextIsUnchanged) {
    for (const char* s : {"", "ascii", "Schädel", "山田^太郎", "홍^길동", "𝄞 U+1D11E", "\xF4\x8F\xBF\xBF"})
        EXPECT_EQ(validUtf8(s), s) << s;
}

TEST(Utf8, EveryMalformedSequenceBecomesOneReplacementPerBadByte) {
    const std::string r = "\xEF\xBF\xBD";
    EXPECT_EQ(validUtf8("Sch\xE4" "del"), "Sch" + r + "del");  // Latin-1 ä
    EXPECT_EQ(validUtf8("\xC0\xAF"), r + r);                     // overlong '/'
    EXPECT_EQ(validUtf8("\xE0\x80\xAF"), r + r + r);             // overlong, three bytes
    EXPECT_EQ(validUtf8("\xED\xA0\x80"), r + r + r);             // a UTF-16 surrogate
    EXPECT_EQ(validUtf8("\xF4\x90\x80\x80"), r + r + r + r);     // above U+10FFFF
    EXPECT_EQ(validUtf8("ab\xE5\xB1"), "ab" + r + r);            // cut at the end
    EXPECT_EQ(validUtf8("\x80x"), r + "x");                      // a lone continuation byte
}

TEST(Utf8, PrintableTextEscapesControlsAndBoundsTheQuote) {
    EXPECT_EQ(printableText("a\x1b[2Jb\x07\x7f"), "a\\x1B[2Jb\\x07\\x7F");
    EXPECT_EQ(printableText("\xC2\x9B" "31m"), "\\x9B31m");  // C1 CSI
    EXPECT_EQ(printableText("Schädel"), "Schädel");
    EXPECT_EQ(printableText(std::string(100, 'x'), 10), std::string(10, 'x') + "…");
    EXPECT_EQ(printableText("\xFF"), "\xEF\xBF\xBD");
}

}  // namespace
}  // namespace hdrvr
