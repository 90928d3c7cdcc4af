#pragma once
// The data rows of a core test that runs at several tree depths: one int
// column "levels" and a row "levels N" per depth.

#include <QTest>

#include <initializer_list>

inline void addLevelRows(std::initializer_list<int> levels)
{
    QTest::addColumn<int>("levels");
    for (const int l : levels)
        QTest::addRow("levels %d", l) << l;
}
