#pragma once
// Every key of the studio, in one table: Help › Keyboard Shortcuts shows it, docs/studio.md
// lists the same, and the tests check the tools' keys are in it.
#include <QString>

#include <vector>

namespace tl::app {

struct Shortcut {
    QString keys;
    QString does;
};
struct ShortcutGroup {
    QString title;
    std::vector<Shortcut> shortcuts;
};

const std::vector<ShortcutGroup>& studioShortcuts();
/// The table as HTML, for the help dialog.
QString shortcutsHtml();

}  // namespace tl::app
