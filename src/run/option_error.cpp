#include "vedem/run/option_error.hpp"

#include "vedem/core/error.hpp"

namespace vedem {

void throw_option_error(const OptionField& field, const std::string& value,
                        const std::string& rule) {
  if (field.option.empty()) throw Error(field.where + " = " + value + " must " + rule);
  throw Error(field.option + " = " + value + " must " + rule + " (" + field.where + ")");
}

}  // namespace vedem
