// Pieces of self-contained HTML documents (the evaluation report): escaping text, and
// embedding binary files (PNG plots, MP4 video) as base64 data URIs, so one file holds
// everything and opens anywhere without its folder.
#pragma once

#include <string>

namespace cascade::io {

/// `text` with &, <, >, " and ' replaced by entities: safe in element content and in
/// quoted attribute values.
std::string HtmlEscape(const std::string& text);

/// Standard base64 (RFC 4648, with '=' padding, no line breaks) of `bytes`.
std::string Base64Encode(const std::string& bytes);

/// "data:<mime>;base64,<bytes in base64>".
std::string DataUri(const std::string& mime, const std::string& bytes);

}  // namespace cascade::io
