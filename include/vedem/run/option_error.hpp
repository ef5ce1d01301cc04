// vedem run: the error of a command-level options struct (SimulateOptions, FitRunOptions, ...)
// whose field breaks its rule, in one form for every command:
//   "<option> = <value> must <rule> (<Struct>::<field>)"   a field the command line sets
//   "<Struct>::<field> = <value> must <rule>"              a field only a library caller sets
// so that the program's user reads the option they typed and a library caller the field.
#pragma once

#include <string>

namespace vedem {

struct OptionField {
  std::string where;   // the struct and field, "SimulateOptions::threads"
  std::string option;  // the command-line option, "--threads" ("" when there is none)
};

// Throws vedem::Error with the message above; `value` is the value as text (strings quoted by
// the caller).
[[noreturn]] void throw_option_error(const OptionField& field, const std::string& value,
                                     const std::string& rule);

}  // namespace vedem
