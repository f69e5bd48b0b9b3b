#include "compare.hpp"

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "worker_protocol.hpp"

namespace rt::grading {

Image readWorkerImage(const std::string& path, int expectedWidth, int expectedHeight, int owner)
{
    namespace proto = protocol;
    const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error("wrote no image (did it call exit()?)");
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(::fdopen(fd, "rb"), std::fclose);
    if (!f) {
        ::close(fd);
        throw std::runtime_error("the image cannot be read");
    }
    struct stat st{};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) throw std::runtime_error("the image is not a plain file");
    if (owner >= 0 && int(st.st_uid) != owner) throw std::runtime_error("the image file was not written by the render");
    proto::ImageHeader header{};
    if (std::fread(&header, sizeof header, 1, f.get()) != 1 || header.magic != proto::kImageMagic)
        throw std::runtime_error("the image file is not one the worker writes");
    if (header.width != expectedWidth || header.height != expectedHeight)
        throw std::runtime_error("the image is " + std::to_string(header.width) + "x" + std::to_string(header.height) +
                                 ", the scene asks for " + std::to_string(expectedWidth) + "x" + std::to_string(expectedHeight));
    const std::size_t expectedBytes = sizeof header + std::size_t(expectedWidth) * std::size_t(expectedHeight) * sizeof(Color);
    if (std::size_t(st.st_size) != expectedBytes) throw std::runtime_error("the image file has the wrong length");
    Image image(expectedWidth, expectedHeight);
    if (std::fread(image.pixels().data(), sizeof(Color), image.pixels().size(), f.get()) != image.pixels().size())
        throw std::runtime_error("the image file is cut short");
    return image;
}

}  // namespace rt::grading
