// PNG files through libpng's classic API. Its errors longjmp back to the
// setjmp of the helper that made the call; those helpers hold only plain
// data, so no C++ object is skipped by a jump.
// Implements: REQ-PER-009
// SPDX-License-Identifier: Apache-2.0
#include "ssm/perception/png.hpp"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include "ssm/json/strict.hpp"
#include "ssm/output/atomic.hpp"

namespace ssm::perception {
namespace {

struct Source {
    const unsigned char* data;
    size_t size, at;
};
struct Sink {
    std::string* out;
    bool failed;
};

void on_error(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void on_warning(png_structp, png_const_charp) {}  // a warning changes nothing decoded

void read_bytes(png_structp png, png_bytep out, png_size_t n) {
    auto* s = static_cast<Source*>(png_get_io_ptr(png));
    if (s->size - s->at < n)
        png_error(png, "truncated");
    std::memcpy(out, s->data + s->at, n);
    s->at += n;
}

void write_bytes(png_structp png, png_bytep data, png_size_t n) {
    auto* s = static_cast<Sink*>(png_get_io_ptr(png));
    try {
        s->out->append(reinterpret_cast<const char*>(data), n);
    } catch (...) {  // no exception crosses libpng's C frames
        s->failed = true;
        png_error(png, "out of memory");
    }
}
void flush_bytes(png_structp) {}

struct Header {
    png_uint_32 width = 0, height = 0;
    int depth = 0, colour = 0;
};

// Reads the header and sets the transformations; false on any error. exact:
// grey only, as stored (16 bits in host order).
bool read_header(png_structp png, png_infop info, Source* src, bool exact, Header* h) {
    if (setjmp(png_jmpbuf(png)))
        return false;
    png_set_read_fn(png, src, read_bytes);
    png_read_info(png, info);
    png_get_IHDR(png, info, &h->width, &h->height, &h->depth, &h->colour, nullptr, nullptr, nullptr);
    if (exact) {
        if (h->colour != PNG_COLOR_TYPE_GRAY || (h->depth != 8 && h->depth != 16))
            return false;
        if (h->depth == 16)
            png_set_swap(png);  // PNG is big-endian
    } else {
        png_set_strip_16(png);
        png_set_palette_to_rgb(png);
        png_set_expand_gray_1_2_4_to_8(png);
        png_set_gray_to_rgb(png);
        png_set_strip_alpha(png);
        png_set_bgr(png);
        h->depth = 8;
    }
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    // The rows the caller allocates: exactly what libpng will write into them.
    return png_get_rowbytes(png, info) == size_t(h->width) * (exact ? size_t(h->depth / 8) : 3u);
}

bool read_rows(png_structp png, png_infop info, png_bytepp rows) {
    if (setjmp(png_jmpbuf(png)))
        return false;
    png_read_image(png, rows);
    png_read_end(png, info);
    return true;
}

bool write_all(png_structp png, png_infop info, Sink* sink, const Header* h, png_bytepp rows) {
    if (setjmp(png_jmpbuf(png)))
        return false;
    png_set_write_fn(png, sink, write_bytes, flush_bytes);
    png_set_IHDR(png, info, h->width, h->height, h->depth, h->colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 1);  // as OpenCV writes PNG by default: fast, run-length strategy
    png_set_compression_strategy(png, Z_RLE);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_write_info(png, info);
    if (h->depth == 16)
        png_set_swap(png);
    if (h->colour & PNG_COLOR_MASK_COLOR)
        png_set_bgr(png);
    png_write_image(png, rows);
    png_write_end(png, nullptr);
    return true;
}

std::vector<png_bytep> row_pointers(const cv::Mat& m) {
    std::vector<png_bytep> rows(size_t(m.rows));
    for (int r = 0; r < m.rows; ++r)
        rows[size_t(r)] = const_cast<png_bytep>(m.ptr<unsigned char>(r));
    return rows;
}

}  // namespace

cv::Mat decode_png(const std::string& bytes, bool exact) {
    if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
        return cv::Mat();
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    Source src{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
    Header h;
    cv::Mat m;
    if (info && read_header(png, info, &src, exact, &h) && h.width > 0 && h.height > 0 && h.width <= 1u << 15 &&
        h.height <= 1u << 15) {
        m.create(int(h.height), int(h.width), exact ? (h.depth == 16 ? CV_16UC1 : CV_8UC1) : CV_8UC3);
        std::vector<png_bytep> rows = row_pointers(m);
        if (!read_rows(png, info, rows.data()))
            m.release();
    }
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    return m;
}

cv::Mat read_png_bgr(const std::string& path) {
    try {
        return decode_png(ssm::json::read_file(path, std::size_t(256) << 20), false);
    } catch (const ssm::json::InputError&) {
        return cv::Mat();
    }
}

namespace {
// The PNG bytes of an image write_png takes; empty for any other or on failure.
std::string encode_png(const cv::Mat& image) {
    const int depth = image.depth() == CV_16U ? 16 : image.depth() == CV_8U ? 8 : 0;
    const int ch = image.channels();
    if (image.empty() || depth == 0 || (ch != 1 && ch != 3 && ch != 4))
        return "";
    const Header h{png_uint_32(image.cols), png_uint_32(image.rows), depth,
                   ch == 1   ? PNG_COLOR_TYPE_GRAY
                   : ch == 3 ? PNG_COLOR_TYPE_RGB
                             : PNG_COLOR_TYPE_RGB_ALPHA};
    std::string bytes;
    Sink sink{&bytes, false};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    const cv::Mat m = image.isContinuous() ? image : image.clone();
    std::vector<png_bytep> rows = row_pointers(m);
    const bool ok = info && write_all(png, info, &sink, &h, rows.data()) && !sink.failed;
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return ok ? bytes : "";
}
}  // namespace

bool write_png(const std::string& path, const cv::Mat& image) {
    const std::string bytes = encode_png(image);
    if (bytes.empty())
        return false;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f)
        return false;
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    return std::fclose(f) == 0 && written;
}

// Implements: REQ-PER-015
// The output module's AtomicFile with a hidden temporary (REQ-OUT-001).
bool publish_png(const std::string& path, const cv::Mat& image, int64_t mtime_ns) {
    const std::string bytes = encode_png(image);
    if (bytes.empty())
        return false;
    try {
        output::AtomicFile f(path, true);
        f.write(bytes);
        if (mtime_ns >= 0)
            f.set_mtime_ns(mtime_ns);
        f.commit();
        return true;
    } catch (const output::OutputError&) {
        return false;  // the temporary is removed; the previous file, if any, stays
    }
}

}  // namespace ssm::perception
