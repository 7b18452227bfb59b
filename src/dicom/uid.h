#pragma once
// DICOM UIDs for everything hdrvr writes. Standard library only.
//
// PS3.5 §9.1: a UID is digits and '.', at most 64 characters, components separated by '.', each
// component a decimal integer without leading zeroes (a component may be "0"). PS3.5 §B.2: a UID
// may be "2.25." followed by a UUID (ITU-T X.667 / RFC 4122) written as one decimal integer, which
// needs no registered root and is unique without coordination.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace hdrvr::dicom {

// A new UID: "2.25." + a random (version 4, RFC 4122 §4.4) UUID as a decimal integer, at most 44
// characters. Every call gives a new one (122 random bits from std::random_device); safe to call
// from several threads. This is the one place hdrvr makes UIDs.
std::string generateUid();

// "2.25." + the 128-bit UUID `uuid` (most significant byte first) as a decimal integer (PS3.5 §B.2):
// 00000000-0000-0000-0000-000000000001 → "2.25.1"; f81d4fae-7dec-11d0-a765-00a0c91e6bf6 →
// "2.25.329800735698586629295641978511506172918" (the example of PS3.5 §B.2).
std::string uidFromUuid(const std::array<std::uint8_t, 16>& uuid);

// Whether `uid` follows PS3.5 §9.1 (see above); "" is not a UID.
bool isValidUid(std::string_view uid);

}  // namespace hdrvr::dicom
