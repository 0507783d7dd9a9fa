"""Spoken input, offline: a recogniser whose language is the loaded scene's.

- :mod:`studio.speech.heard`: what was heard (words, timings, confidence), pure data;
- :mod:`studio.speech.grammar`: the scene's words and the sentences its language model is made from;
- :mod:`studio.speech.ngram`: those sentences counted as a backoff trigram (ARPA text);
- :mod:`studio.speech.listening`: when a reading is acted on or asked back; word times for fusion;
- :mod:`studio.speech.pronounce`: a pronunciation for every one of those words;
- :mod:`studio.speech.audio`: WAV files and raw samples checked and brought to 16 kHz mono;
- :mod:`studio.speech.recogniser`: pocketsphinx, imported only here and only when audio comes
  (one recogniser per scene content, rebuilt when the scene changes).
"""
