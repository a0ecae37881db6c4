#pragma once
// CRC-32C (Castagnoli), the checksum of every 1024-byte page of an ASTM E57 file.

#include <cstddef>
#include <cstdint>

namespace travex::perception {

/// CRC-32C of `size` bytes: reflected polynomial 0x82F63B78, initial value and final XOR
/// 0xFFFFFFFF (RFC 3720 §B.4, iSCSI; ASTM E2807 §8.1). crc32c("123456789") == 0xE3069283.
/// Chain calls by passing the previous result as `crc` (0 starts a new checksum).
/// Uses the SSE4.2 crc32 instruction when the CPU has it, else slicing-by-8 tables; both give
/// the same value. Complexity O(size); about 1 byte/cycle without SSE4.2.
[[nodiscard]] std::uint32_t crc32c(const void* data, std::size_t size, std::uint32_t crc = 0);

/// The table-driven implementation alone (for tests and CPUs without SSE4.2).
[[nodiscard]] std::uint32_t crc32cPortable(const void* data, std::size_t size,
                                           std::uint32_t crc = 0);

/// True when crc32c() runs on the SSE4.2 instruction on this CPU.
[[nodiscard]] bool crc32cHardwareAvailable();

}  // namespace travex::perception
