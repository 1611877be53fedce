#pragma once
// The active tool's options in the tool bar (ToolBinding::options): a light brush's colour,
// intensity and thickness, its speed mode. Each new item the tool makes takes them
// (Gesture::options); changing one edits nothing already drawn.
#include <QWidget>

class QHBoxLayout;

namespace tl::app::editing {

class ViewportTools;

class ToolOptionsBar : public QWidget {
    Q_OBJECT
public:
    explicit ToolOptionsBar(ViewportTools* tools, QWidget* parent = nullptr);

private:
    void rebuild();

    ViewportTools* m_tools;
    QHBoxLayout* m_layout;
};

}  // namespace tl::app::editing
