// Text for the overlay line: a 5x7 bitmap font authored for this project (printable ASCII 32-126;
// anything else draws as a hollow box), drawn straight into an Image. A character cell is 6x8
// font pixels (one column and one row of spacing), each font pixel `scale` x `scale` image pixels.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "refshape/render/image.h"

namespace refshape::render {

using Rgb = std::array<std::uint8_t, 3>;

constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;
constexpr int kCellWidth = 6;
constexpr int kCellHeight = 8;

// The 7 rows of a glyph, bit 4 = leftmost column.
std::array<std::uint8_t, kGlyphHeight> GlyphRows(char c);

// Width and height in image pixels of `text` drawn at `scale`.
inline int TextWidth(std::string_view text, int scale) {
  return static_cast<int>(text.size()) * kCellWidth * scale;
}
inline int TextHeight(int scale) { return kCellHeight * scale; }

// Draws `text` with its top-left corner at (x, y); clipped to the image. Does not allocate.
void DrawText(Image* image, int x, int y, std::string_view text, int scale, Rgb color);

// Blends a filled rectangle over the image: out = (1 - alpha) out + alpha color. Clipped.
void FillRect(Image* image, int x, int y, int w, int h, Rgb color, double alpha);

}  // namespace refshape::render
