#pragma once

namespace rowtrace {

// Prints the versions of the libraries rowtrace runs on, the ISA and the thread count.
void PrintInfo();

}  // namespace rowtrace
