#pragma once
/// @file parse_cursor.hpp
/// Bounds-checked cursors over a file held in memory, shared by the mesh readers. Every failure throws a
/// ParseError naming the file and the 1-based line (text) or the byte offset (binary).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

namespace softinv {

/// The whole content of a file; throws ParseError (line 0) when it cannot be opened or read.
std::string read_file_bytes(const std::filesystem::path& path);

/// Reads whitespace-separated tokens and numbers from a text buffer, tracking the line number.
class TextCursor {
 public:
  /// @param[in] data  the text; must outlive the cursor
  /// @param[in] file  a name for the text in error messages
  TextCursor(std::string_view data, std::string file) : data_(data), file_(std::move(file)) {}

  /// Next token (empty at end of data); skips whitespace, counting newlines.
  std::string_view token();
  /// The next token without consuming it (empty at end of data).
  std::string_view peek();
  /// Next token; throws "expected <what>, got end of file" at the end.
  std::string_view require_token(std::string_view what);
  /// Next token, which must equal `keyword`.
  void expect(std::string_view keyword);
  /// Next token as an integer in [lo, hi]; `what` names the value in the message.
  std::int64_t integer(std::string_view what, std::int64_t lo, std::int64_t hi);
  /// Next token as a finite double.
  double real(std::string_view what);
  /// The rest of the current line (without the newline), and moves to the next line.
  std::string_view rest_of_line();
  /// Skips blanks and tabs; true when the current line has no more tokens.
  bool at_line_end();
  /// True when only whitespace remains.
  bool at_end();

  /// Throws when `count` items of at least `min_bytes` each cannot fit in the rest of the data:
  /// guards allocations against huge counts in malformed headers.
  void check_count(std::int64_t count, std::size_t min_bytes, std::string_view what) const;

  [[noreturn]] void fail(const std::string& what) const;
  [[nodiscard]] std::size_t line() const { return line_; }
  [[nodiscard]] std::size_t position() const { return pos_; }
  /// Moves to byte `pos` (used when a text header is followed by binary data), recounting nothing:
  /// `lines` newlines are added to the line count.
  void seek(std::size_t pos, std::size_t lines) { pos_ = pos; line_ += lines; }
  [[nodiscard]] std::string_view data() const { return data_; }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  void skip_space();

  std::string_view data_;
  std::string file_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

/// Reads fixed-size binary values from a buffer; errors give the byte offset.
class ByteCursor {
 public:
  enum class Endian { little, big };

  ByteCursor(std::string_view data, std::string file, std::size_t pos, Endian endian)
      : data_(data), file_(std::move(file)), pos_(pos), endian_(endian) {}

  /// Next `size`-byte unsigned value (size ∈ {1, 2, 4, 8}), byte order applied.
  std::uint64_t raw(std::size_t size, std::string_view what);
  std::int32_t int32(std::string_view what) { return static_cast<std::int32_t>(raw(4, what)); }
  std::uint32_t uint32(std::string_view what) { return static_cast<std::uint32_t>(raw(4, what)); }
  float float32(std::string_view what);
  double float64(std::string_view what);
  void skip(std::size_t bytes, std::string_view what);
  /// Throws unless `count` items of `item_bytes` each fit in the rest of the data.
  void check_count(std::uint64_t count, std::size_t item_bytes, std::string_view what) const;

  [[noreturn]] void fail(const std::string& what) const;
  [[nodiscard]] std::size_t position() const { return pos_; }

 private:
  std::string_view data_;
  std::string file_;
  std::size_t pos_;
  Endian endian_;
};

}  // namespace softinv
