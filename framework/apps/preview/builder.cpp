#include "builder.hpp"

#include <cstring>
#include <filesystem>
#include <regex>
#include <sstream>

namespace rt::preview {

namespace fs = std::filesystem;

void BuildState::setError(const std::string& log)
{
    error = log;
    errors.clear();
    static const std::regex location(R"(([^\s:]+\.(cpp|hpp|h|cc)):(\d+):(\d+:)?\s*(fatal )?error:.*)");
    std::istringstream in(log);
    std::string line;
    while (std::getline(in, line)) {
        std::smatch m;
        if (std::regex_search(line, m, location)) {
            std::string text = m.str(0);
            // The file's name, not its whole path: the panel is narrow.
            const std::string file = m.str(1);
            const std::string base = fs::path(file).filename().string();
            text.replace(m.position(0), file.size(), base);
            // GCC quotes with typographic quotes; the panel's font has ASCII only.
            for (const char* quote : {"\u2018", "\u2019", "\u201c", "\u201d"})
                for (std::size_t at; (at = text.find(quote)) != std::string::npos;) text.replace(at, std::strlen(quote), "'");
            errors.push_back(text);
        }
    }
}

Builder::~Builder()
{
    if (thread_.joinable()) thread_.join();
}

void Builder::start(TreePlugin& tree)
{
    if (running()) return;
    done_ = false;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        progress_ = BuildProgress{};
        error_.clear();
    }
    thread_ = std::thread([this, &tree] {
        std::string error;
        try {
            tree.build([this](const std::string& line) {
                std::lock_guard<std::mutex> lock(mutex_);
                progress_.read(line);
            });
        } catch (const std::exception& e) {
            error = e.what();
        }
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = error;
        done_ = true;
    });
}

bool Builder::finished(std::string& error)
{
    if (!running() || !done_.load()) return false;
    thread_.join();
    std::lock_guard<std::mutex> lock(mutex_);
    error = error_;
    return true;
}

BuildProgress Builder::progress()
{
    std::lock_guard<std::mutex> lock(mutex_);
    return progress_;
}

}  // namespace rt::preview
