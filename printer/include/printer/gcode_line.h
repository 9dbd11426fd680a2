#pragma once
// Framing of G-code lines for the serial protocol: comments stripped, `N<n> <cmd>*<cs>`,
// checksum = XOR of every byte before the `*`, at most kMaxFramedBytes bytes a line.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/result.h"

namespace rolypoly::printer {

// Marlin and Prusa cut a line at 95 characters; we keep each framed line, newline included,
// within this many bytes so that no firmware ever truncates one.
inline constexpr std::size_t kMaxFramedBytes = 95;

// Removes `;…` and `(…)` comments and surrounding whitespace. Safe for any input.
std::string strip_comment(std::string_view line);

// XOR of all bytes.
std::uint8_t checksum(std::string_view bytes);

// "N<number> <command>*<checksum>\n". Precondition: command is sendable.
std::string frame_line(long number, std::string_view command);

// Checks that a stripped command can be sent: ASCII printable, no `*`, and fits framed
// at `number_hint` (a 7-digit line number by default). Empty commands are not sendable.
Status check_sendable(std::string_view command, long number_hint = 9999999);

// The first word of a command ("G1", "M109"), upper-cased; empty for an empty command.
std::string command_word(std::string_view command);

}  // namespace rolypoly::printer
