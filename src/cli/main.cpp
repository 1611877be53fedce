// timelight's one executable: the batch command line, which opens the studio (app/) when given
// no command or a file.
#include "app/studio.h"
#include "cli/commands.h"

int main(int argc, char** argv) {
    const tl::cli::StudioEntry studio{
        [] { return tl::app::hasDisplay(); },
        [] { return tl::app::noDisplayReason(); },
        [](const tl::cli::Args& files) { return tl::app::runStudio(files); },
    };
    return tl::cli::run(argc, argv, &studio);
}
