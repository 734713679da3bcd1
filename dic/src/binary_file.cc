#include "binary_file.h"

#include <limits>

#include "kolsky/data/error.h"

namespace kolsky::dic::detail {

namespace fs = std::filesystem;

BinaryFile::BinaryFile(const fs::path& path, std::string format)
    : path_(path), format_(std::move(format)) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw data::InputError(path.string(), 0, "", "no such file");
  if (!fs::is_regular_file(path, ec))
    throw data::InputError(path.string(), 0, "", "not a regular file");
  size_ = fs::file_size(path, ec);
  if (ec || size_ == 0) throw data::InputError(path.string(), 0, "", "empty file");
  in_.open(path, std::ios::binary);
  if (!in_) throw data::InputError(path.string(), 0, "", "cannot open");
}

void BinaryFile::fail(const std::string& field, const std::string& why) const {
  throw data::InputError(path_.string(), 0, field, format_ + ": " + why);
}

void BinaryFile::require_inside(std::uint64_t offset, std::uint64_t count,
                                const std::string& field) const {
  if (offset > size_ || count > size_ - offset) {
    fail(field, "bytes " + std::to_string(offset) + " to " + std::to_string(offset + count) +
                    " lie past the end of the file (" + std::to_string(size_) +
                    " bytes): truncated or a bad offset");
  }
}

std::vector<unsigned char> BinaryFile::bytes(std::uint64_t offset, std::uint64_t count,
                                             const std::string& field) {
  require_inside(offset, count, field);
  std::vector<unsigned char> out(static_cast<std::size_t>(count));
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(offset));
  in_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(count));
  if (!in_) fail(field, "read failed at offset " + std::to_string(offset));
  return out;
}

namespace {
std::uint64_t little_endian(const std::vector<unsigned char>& b) {
  std::uint64_t v = 0;
  for (std::size_t i = b.size(); i-- > 0;) v = v << 8 | b[i];
  return v;
}
}  // namespace

std::uint16_t BinaryFile::u16(std::uint64_t offset, const std::string& field) {
  return static_cast<std::uint16_t>(little_endian(bytes(offset, 2, field)));
}
std::uint32_t BinaryFile::u32(std::uint64_t offset, const std::string& field) {
  return static_cast<std::uint32_t>(little_endian(bytes(offset, 4, field)));
}
std::int32_t BinaryFile::i32(std::uint64_t offset, const std::string& field) {
  return static_cast<std::int32_t>(u32(offset, field));
}
std::uint64_t BinaryFile::u64(std::uint64_t offset, const std::string& field) {
  return little_endian(bytes(offset, 8, field));
}

std::uint64_t frame_bytes(int width, int height, int bits) {
  const std::uint64_t pixels =
      static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  return (pixels * static_cast<std::uint64_t>(bits) + 7) / 8;
}

cv::Mat unpack_frame(const std::vector<unsigned char>& data, int width, int height, int bits,
                     bool bottom_up) {
  cv::Mat out(height, width, bits == 8 ? CV_8U : CV_16U);
  const std::size_t w = static_cast<std::size_t>(width);
  std::uint64_t bit = 0;  // running bit position for packed data
  for (int stored = 0; stored < height; ++stored) {
    const int r = bottom_up ? height - 1 - stored : stored;
    const std::size_t base = static_cast<std::size_t>(stored) * w;
    if (bits == 8) {
      auto* row = out.ptr<unsigned char>(r);
      for (std::size_t c = 0; c < w; ++c) row[c] = data[base + c];
    } else if (bits == 16) {
      auto* row = out.ptr<std::uint16_t>(r);
      for (std::size_t c = 0; c < w; ++c) {
        const std::size_t k = 2 * (base + c);
        row[c] = static_cast<std::uint16_t>(data[k] | data[k + 1] << 8);
      }
    } else {  // packed, most significant bit first
      auto* row = out.ptr<std::uint16_t>(r);
      for (std::size_t c = 0; c < w; ++c) {
        unsigned v = 0;
        for (int b = 0; b < bits; ++b, ++bit) {
          v = v << 1 | ((data[bit >> 3] >> (7 - (bit & 7))) & 1u);
        }
        row[c] = static_cast<std::uint16_t>(v);
      }
    }
  }
  return out;
}

}  // namespace kolsky::dic::detail
