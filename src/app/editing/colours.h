#pragma once
// The colours the toolkit's widgets share, so the bar graph, the curve editor and the lanes read
// as one family on the studio's dark theme.
#include <QColor>

namespace tl::app::editing::colours {

inline const QColor kBackground(30, 30, 32);
inline const QColor kFrame(58, 58, 63);
inline const QColor kGridLabel(140, 140, 146);
inline const QColor kText(214, 214, 214);
inline const QColor kValue(208, 160, 64);    // the edited values: bars, the curve
inline const QColor kAccent(120, 170, 230);  // the playhead and the selection

}  // namespace tl::app::editing::colours
