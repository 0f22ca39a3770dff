#include "viaface/base/error.h"

#include <utility>

namespace viaface {
namespace {

// "file: place: cause", leaving out empty parts so a message never starts with ": ".
std::string JoinMessage(const std::string& file, const std::string& place, const std::string& cause) {
  std::string message;
  for (const std::string* part : {&file, &place, &cause}) {
    if (part->empty()) continue;
    if (!message.empty()) message += ": ";
    message += *part;
  }
  return message;
}

}  // namespace

InputError::InputError(std::string file, std::string place, std::string cause)
    : std::runtime_error(JoinMessage(file, place, cause)),
      file_(std::move(file)),
      place_(std::move(place)),
      cause_(std::move(cause)) {}

}  // namespace viaface
