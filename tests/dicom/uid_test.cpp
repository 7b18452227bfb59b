// UIDs for what hdrvr writes: PS3.5 §9.1 syntax, the §B.2 UUID form, uniqueness across calls and threads.
#include "dicom/uid.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <thread>
#include <vector>

namespace hdrvr::dicom {
namespace {

// The UUID of a "2.25." UID, decoded from its decimal integer (multiply by 10, add the digit).
std::array<std::uint8_t, 16> uuidOf(const std::string& uid) {
    std::array<std::uint8_t, 16> n{};
    for (const char c : uid.substr(5)) {
        unsigned carry = static_cast<unsigned>(c - '0');
        for (size_t i = n.size(); i-- > 0;) {
            const unsigned cur = n[i] * 10u + carry;
            n[i] = static_cast<std::uint8_t>(cur & 0xFF);
            carry = cur >> 8;
        }
        EXPECT_EQ(carry, 0u) << uid << " does not fit in 128 bits";
    }
    return n;
}

TEST(Uid, UuidAsOneDecimalIntegerFollowsPs35B2) {
    // PS3.5 §B.2's own example: f81d4fae-7dec-11d0-a765-00a0c91e6bf6.
    EXPECT_EQ(uidFromUuid({0xf8, 0x1d, 0x4f, 0xae, 0x7d, 0xec, 0x11, 0xd0, 0xa7, 0x65, 0x00, 0xa0, 0xc9, 0x1e, 0x6b, 0xf6}),
              "2.25.329800735698586629295641978511506172918");
    // Edges: zero is the one integer written as "0"; 1; 2^64 (carry into the upper half); 2^128 − 1
    // (39 digits, the longest: 44 characters in all).
    EXPECT_EQ(uidFromUuid({}), "2.25.0");
    std::array<std::uint8_t, 16> one{};
    one[15] = 1;
    EXPECT_EQ(uidFromUuid(one), "2.25.1");
    std::array<std::uint8_t, 16> two64{};
    two64[7] = 1;
    EXPECT_EQ(uidFromUuid(two64), "2.25.18446744073709551616");
    std::array<std::uint8_t, 16> max{};
    max.fill(0xFF);
    EXPECT_EQ(uidFromUuid(max), "2.25.340282366920938463463374607431768211455");
    EXPECT_EQ(uidFromUuid(max).size(), 44u);
}

TEST(Uid, SyntaxCheckFollowsPs35Section91) {
    const std::string sixtyFour = "1.2." + std::string(60, '9');
    ASSERT_EQ(sixtyFour.size(), 64u);
    const struct {
        std::string uid;
        bool valid;
    } rows[] = {
        {"1.2.840.10008.5.1.4.1.1.2", true},  // CT Image Storage
        {"2.25.0", true},                     // a component may be "0"
        {"0", true},
        {sixtyFour, true},
        {sixtyFour + "9", false},             // 65 characters
        {"", false},
        {"1.02.3", false},                    // leading zero in a component
        {"2.25.2389104471625843370199411021.3.0001", false},  // what the phantom used to write
        {"1..2", false},
        {".1.2", false},
        {"1.2.", false},
        {"1.2a", false},
        {" 1.2", false},
        {"-1.2", false},
    };
    for (const auto& r : rows) EXPECT_EQ(isValidUid(r.uid), r.valid) << "'" << r.uid << "'";
    EXPECT_FALSE(isValidUid(std::string_view("1.2\0", 4)));  // a trailing NUL pad is not part of a UID
}

TEST(Uid, GeneratedUidsAreValidVersion4UuidsAndNeverRepeat) {
    std::set<std::string> seen;
    for (int i = 0; i < 20000; ++i) {
        const std::string u = generateUid();
        ASSERT_TRUE(isValidUid(u)) << u;
        ASSERT_EQ(u.rfind("2.25.", 0), 0u) << u;
        ASSERT_LE(u.size(), 44u) << u;
        // RFC 4122 §4.4: version 4 in octet 6's high nibble, variant 10 in octet 8's top bits.
        const auto uuid = uuidOf(u);
        ASSERT_EQ(uuid[6] >> 4, 4) << u;
        ASSERT_EQ(uuid[8] >> 6, 2) << u;
        ASSERT_TRUE(seen.insert(u).second) << "repeated " << u << " after " << i << " calls";
    }
}

TEST(Uid, ThreadsGetDistinctUids) {
    // writeHeadPhantom and any later writer may call generateUid from parallel workers.
    constexpr int kThreads = 4, kEach = 2000;
    std::vector<std::vector<std::string>> got(kThreads);
    std::vector<std::thread> workers;
    for (int t = 0; t < kThreads; ++t)
        workers.emplace_back([&got, t] {
            for (int i = 0; i < kEach; ++i) got[static_cast<size_t>(t)].push_back(generateUid());
        });
    for (auto& w : workers) w.join();
    std::set<std::string> all;
    for (const auto& g : got) all.insert(g.begin(), g.end());
    EXPECT_EQ(all.size(), static_cast<size_t>(kThreads * kEach));
}

}  // namespace
}  // namespace hdrvr::dicom
