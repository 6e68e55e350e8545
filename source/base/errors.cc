#include <lamella/base/errors.h>

#include <cctype>
#include <sstream>

namespace lamella
{
  std::string collapse_whitespace(const std::string &text)
  {
    std::string out;
    bool        blank = false;
    for (const char ch : text)
      {
        if (std::isspace(static_cast<unsigned char>(ch)))
          blank = !out.empty();
        else
          {
            if (blank)
              out += ' ';
            out += ch;
            blank = false;
          }
      }
    return out;
  }

  std::string one_line(const dealii::ExceptionBase &exc)
  {
    std::ostringstream info;
    exc.print_info(info);
    std::string text = collapse_whitespace(info.str());
    return text.empty() ? collapse_whitespace(exc.get_exc_name()) : text;
  }
} // namespace lamella
