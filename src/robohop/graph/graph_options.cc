#include "robohop/graph/graph_options.h"

#include <algorithm>
#include <cctype>

#include "robohop/core/error.h"

namespace robohop {

bool GraphOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!fields::CheckRanges(*this, error)) return false;  // the declared ranges (Describe)
  // Enums out of their declared values (a cast) have no name.
  if (std::string(IntraModeName(intra_mode)) == "unknown") return fail("intra_mode has an unknown value");
  if (std::string(AssociationName(association)) == "unknown") return fail("association has an unknown value");
  return true;
}

const char* AssociationName(Association association) { return fields::NameOf(association); }

Association ParseAssociation(const std::string& text, const std::string& option) {
  return fields::ParseEnum<Association>(text, option);
}

const char* IntraModeName(IntraMode mode) { return fields::NameOf(mode); }

IntraMode ParseIntraMode(const std::string& text, const std::string& option) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  try {
    return fields::ParseEnum<IntraMode>(t, option);
  } catch (const Error&) {  // naming the text as given
    throw Error(option + ": " + fields::ChoicesText(fields::EnumChoices<IntraMode>().c_str()) + ", got '" + text +
                "'");
  }
}

}  // namespace robohop
