// PNG files through libpng (the depth and colour images of sessions, the
// replay's overlay): OpenCV's image codecs would link GDAL, Poppler, HDF5 and
// a hundred more libraries into every command. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace ssm::perception {

// Decodes PNG bytes. exact: a grey image as stored (CV_8UC1 or CV_16UC1),
// any other kind refused; else any PNG as 8-bit BGR (CV_8UC3: palette
// expanded, grey to colour, alpha dropped, 16 bits to 8). Empty on failure.
cv::Mat decode_png(const std::string& bytes, bool exact);
// The colour image of a file as 8-bit BGR; empty when it cannot be read.
cv::Mat read_png_bgr(const std::string& path);
// Writes an 8- or 16-bit image of 1, 3 (BGR) or 4 (BGRA) channels; false on
// any failure (a partial file may remain: callers write into a folder they
// discard on failure).
bool write_png(const std::string& path, const cv::Mat& image);
// write_png for a folder read while it is written (a live folder,
// REQ-CHN-014), through the output module: the image goes into a hidden
// temporary beside `path` (".NAME.tmp-...") and is renamed into place, so a
// reader sees the file complete or not at all. With mtime_ns >= 0 (ns since
// the epoch, CLOCK_REALTIME) the file's modification time is set to it before
// the rename. False on any failure, and then neither the temporary nor a new
// file at `path` is left.
bool publish_png(const std::string& path, const cv::Mat& image, int64_t mtime_ns = -1);

}  // namespace ssm::perception
