/// @file parse_cursor.cpp
#include "core/parse_cursor.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/errors.hpp"

namespace softinv {

std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path.string(), 0, "cannot open file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw ParseError(path.string(), 0, "cannot read file (not a regular file?)");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0, std::ios::beg);
  in.read(bytes.data(), size);
  if (!in) throw ParseError(path.string(), 0, "read error");
  return bytes;
}

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

std::string printable(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (const char c : s.substr(0, kMax)) out += (c >= 32 && c < 127) ? c : '?';
  if (s.size() > kMax) out += "...";
  return "'" + out + "'";
}

}  // namespace

void TextCursor::skip_space() {
  while (pos_ < data_.size() && is_space(data_[pos_])) {
    if (data_[pos_] == '\n') ++line_;
    ++pos_;
  }
}

std::string_view TextCursor::token() {
  skip_space();
  const std::size_t begin = pos_;
  while (pos_ < data_.size() && !is_space(data_[pos_])) ++pos_;
  return data_.substr(begin, pos_ - begin);
}

std::string_view TextCursor::peek() {
  const std::size_t pos = pos_, line = line_;
  const std::string_view t = token();
  pos_ = pos;
  line_ = line;
  return t;
}

std::string_view TextCursor::require_token(std::string_view what) {
  const std::string_view t = token();
  if (t.empty()) fail("expected " + std::string(what) + ", got end of file");
  return t;
}

void TextCursor::expect(std::string_view keyword) {
  const std::string_view t = require_token(keyword);
  if (t != keyword) fail("expected '" + std::string(keyword) + "', got " + printable(t));
}

std::int64_t TextCursor::integer(std::string_view what, std::int64_t lo, std::int64_t hi) {
  const std::string_view t = require_token(what);
  std::int64_t value = 0;
  const char* first = t.data();
  if (*first == '+') ++first;
  const auto [end, ec] = std::from_chars(first, t.data() + t.size(), value);
  if (ec == std::errc::result_out_of_range) fail(std::string(what) + " out of range: " + printable(t));
  if (ec != std::errc() || end != t.data() + t.size())
    fail("expected " + std::string(what) + " (an integer), got " + printable(t));
  if (value < lo || value > hi)
    fail("expected " + std::string(what) + " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
         std::to_string(value));
  return value;
}

double TextCursor::real(std::string_view what) {
  const std::string_view t = require_token(what);
  double value = 0.0;
  const char* first = t.data();
  if (*first == '+') ++first;
  const auto [end, ec] = std::from_chars(first, t.data() + t.size(), value);
  if ((ec != std::errc() && ec != std::errc::result_out_of_range) || end != t.data() + t.size())
    fail("expected " + std::string(what) + " (a number), got " + printable(t));
  if (!std::isfinite(value)) fail("expected a finite " + std::string(what) + ", got " + printable(t));
  return value;
}

std::string_view TextCursor::rest_of_line() {
  const std::size_t begin = pos_;
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  std::string_view line = data_.substr(begin, pos_ - begin);
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

bool TextCursor::at_line_end() {
  while (pos_ < data_.size() && (data_[pos_] == ' ' || data_[pos_] == '\t' || data_[pos_] == '\r')) ++pos_;
  return pos_ >= data_.size() || data_[pos_] == '\n';
}

bool TextCursor::at_end() {
  skip_space();
  return pos_ >= data_.size();
}

void TextCursor::check_count(std::int64_t count, std::size_t min_bytes, std::string_view what) const {
  const std::size_t left = data_.size() - pos_;
  if (count < 0 || static_cast<std::uint64_t>(count) > left / min_bytes)
    fail(std::string(what) + " count " + std::to_string(count) + " cannot fit in the " + std::to_string(left) +
         " bytes left in the file");
}

void TextCursor::fail(const std::string& what) const { throw ParseError(file_, line_, what); }

std::uint64_t ByteCursor::raw(std::size_t size, std::string_view what) {
  if (data_.size() - pos_ < size) fail("expected " + std::string(what) + ", got end of file");
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(data_[pos_ + i]));
    const std::size_t shift = endian_ == Endian::big ? 8 * (size - 1 - i) : 8 * i;
    value |= byte << shift;
  }
  pos_ += size;
  return value;
}

float ByteCursor::float32(std::string_view what) {
  return std::bit_cast<float>(static_cast<std::uint32_t>(raw(4, what)));
}

double ByteCursor::float64(std::string_view what) { return std::bit_cast<double>(raw(8, what)); }

void ByteCursor::skip(std::size_t bytes, std::string_view what) {
  if (data_.size() - pos_ < bytes) fail("expected " + std::string(what) + ", got end of file");
  pos_ += bytes;
}

void ByteCursor::check_count(std::uint64_t count, std::size_t item_bytes, std::string_view what) const {
  const std::size_t left = data_.size() - pos_;
  if (count > left / item_bytes)
    fail(std::string(what) + " count " + std::to_string(count) + " needs " + std::to_string(item_bytes) +
         " bytes each, only " + std::to_string(left) + " bytes left in the file");
}

void ByteCursor::fail(const std::string& what) const {
  throw ParseError(file_, pos_, "(byte offset) " + what);
}

}  // namespace softinv
